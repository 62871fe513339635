# Modules in dependency order (each may use only those above it).
foreach(module core nn geometry scene views render body eval lift imagine pose2d export pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
