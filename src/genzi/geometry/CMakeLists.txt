genzi_module(geometry
  SOURCES
    camera.cpp
  DEPS
    genzi_core Eigen3::Eigen
)
