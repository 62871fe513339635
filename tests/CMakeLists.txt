add_library(genzi_test_main STATIC test_main.cpp test_paths.cpp)
target_link_libraries(genzi_test_main PUBLIC genzi_core GTest::gtest)
target_include_directories(genzi_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(genzi_test_main PRIVATE
  GENZI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# ctest starts suites in this order when it has no timings from an earlier run (a fresh clone): the modules with
# the longest suites first, so that the last minutes of `ctest -j 2` do not leave a core idle.
foreach(module pipeline lift nn imagine body pose2d core geometry scene views render eval export cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
