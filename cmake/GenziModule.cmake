# One precompiled header of <torch/torch.h>, built once and reused by every target with torch sources.
# A torch TU costs ~20 s and ~1 GB without it; sources that do not include torch skip the PCH.
add_library(genzi_torch_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/torch_pch.cpp)
target_link_libraries(genzi_torch_pch PUBLIC ${TORCH_LIBRARIES})
target_precompile_headers(genzi_torch_pch PRIVATE <torch/torch.h>)

# genzi_use_torch_pch(target SOURCES a.cpp b.cpp): those sources get the torch PCH, the rest of the target does not.
function(genzi_use_torch_pch target)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  get_target_property(all_sources ${target} SOURCES)
  target_precompile_headers(${target} REUSE_FROM genzi_torch_pch)
  foreach(src IN LISTS all_sources)
    if(NOT src IN_LIST ARG_SOURCES)
      set_source_files_properties(${src} TARGET_DIRECTORY ${target} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
    endif()
  endforeach()
endfunction()

# genzi_module(name SOURCES ... TORCH_SOURCES ... DEPS ...): the static library genzi_<name> for src/genzi/<name>.
function(genzi_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;TORCH_SOURCES;DEPS" ${ARGN})
  add_library(genzi_${name} STATIC ${ARG_SOURCES} ${ARG_TORCH_SOURCES})
  target_include_directories(genzi_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(genzi_${name} PUBLIC ${ARG_DEPS})
  if(ARG_TORCH_SOURCES)
    target_link_libraries(genzi_${name} PUBLIC ${TORCH_LIBRARIES})
    genzi_use_torch_pch(genzi_${name} SOURCES ${ARG_TORCH_SOURCES})
  endif()
endfunction()

# genzi_test(module SOURCES ... TORCH_SOURCES ...): tests/<module> as one executable, registered with ctest.
function(genzi_test module)
  cmake_parse_arguments(ARG "" "" "SOURCES;TORCH_SOURCES;DEPS" ${ARGN})
  set(target genzi_${module}_tests)
  add_executable(${target} ${ARG_SOURCES} ${ARG_TORCH_SOURCES})
  target_link_libraries(${target} PRIVATE genzi_test_main genzi_${module} ${ARG_DEPS} GTest::gtest)
  if(ARG_TORCH_SOURCES)
    target_link_libraries(${target} PRIVATE ${TORCH_LIBRARIES})
    genzi_use_torch_pch(${target} SOURCES ${ARG_TORCH_SOURCES})
  endif()
  target_compile_definitions(${target} PRIVATE
    GENZI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GENZI_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES ENVIRONMENT "GLIBC_TUNABLES=glibc.malloc.hugetlb=1"
    DISCOVERY_TIMEOUT 60)
endfunction()
