# Benchmarks measure speed and memory; they never gate CI. Figures are recorded in bench/README.md.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

foreach(module scene views render body lift nn pose2d)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
