genzi_test(geometry
  SOURCES
    camera_test.cpp
)
