genzi_module(render
  SOURCES
    settings.cpp appearance.cpp sampling.cpp renderer.cpp silhouette.cpp
  DEPS
    genzi_geometry genzi_scene TBB::tbb
)
