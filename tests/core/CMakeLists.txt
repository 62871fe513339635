genzi_test(core
  SOURCES
    config_test.cpp error_test.cpp atomic_file_test.cpp
)
