add_library(genzi_test_main STATIC test_main.cpp test_paths.cpp)
target_link_libraries(genzi_test_main PUBLIC genzi_core GTest::gtest)
target_include_directories(genzi_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(genzi_test_main PRIVATE
  GENZI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GENZI_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")

foreach(module core nn geometry scene views render body eval lift imagine pose2d export pipeline cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
