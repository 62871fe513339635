# One precompiled header of <torch/types.h> (ATen, autograd variables and their factories), built once and reused by
# every target with torch sources. A torch TU costs ~20 s and ~1 GB without it; sources that do not include torch
# skip the PCH. Not <torch/torch.h>: its nn, optim, data and jit parts double the PCH (600 MB), and every TU pays for
# loading it (~5 s, more beside another compile); the few sources that use such parts include them themselves.
add_library(genzi_torch_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/torch_pch.cpp)
target_link_libraries(genzi_torch_pch PUBLIC ${TORCH_LIBRARIES})
target_precompile_headers(genzi_torch_pch PRIVATE <torch/types.h>)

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
    GENZI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  genzi_register_test_suites(${target})
endfunction()

# The tests run under the settings runtime::ensure_startup_environment would re-execute them to add, read from
# runtime.h so that the numbers live in one place: one process start per suite instead of two.
file(STRINGS ${PROJECT_SOURCE_DIR}/src/genzi/core/runtime.h GENZI_RUNTIME_CONSTANTS
  REGEX "k(HugePagesTunable|OpenMpSpinCount) = ")
if(NOT GENZI_RUNTIME_CONSTANTS MATCHES "kHugePagesTunable = \"([^\"]+)\".*kOpenMpSpinCount = \"([0-9]+)\"")
  message(FATAL_ERROR "src/genzi/core/runtime.h: kHugePagesTunable and kOpenMpSpinCount not found")
endif()
set(GENZI_TEST_ENVIRONMENT "GLIBC_TUNABLES=${CMAKE_MATCH_1}" "GOMP_SPINCOUNT=${CMAKE_MATCH_2}")
set(GENZI_TEST_EXCLUDE "" CACHE STRING
  "GoogleTest patterns, \":\"-separated, that no registered suite runs (the sanitizer build leaves out the longest)")

# genzi_register_test_suites(target): one ctest test per GoogleTest suite of target, listed after each link
# (cmake/GenziTestSuites.cmake); until the first build, a placeholder test says the binary is not built.
function(genzi_register_test_suites target)
  set(suites_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_suites.cmake)
  set(include_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_include.cmake)
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E env ${GENZI_TEST_ENVIRONMENT}
      ${CMAKE_COMMAND} -D TEST_EXECUTABLE=$<TARGET_FILE:${target}> -D SUITES_FILE=${suites_file}
        -D TEST_EXCLUDE=${GENZI_TEST_EXCLUDE} -P ${PROJECT_SOURCE_DIR}/cmake/GenziTestSuites.cmake
    VERBATIM)
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/GenziTestSuites.cmake)
  file(WRITE ${include_file} "if(EXISTS [==[${suites_file}]==])
  include([==[${suites_file}]==])
  set_tests_properties(\${GENZI_TEST_SUITES} PROPERTIES
    WORKING_DIRECTORY [==[${CMAKE_BINARY_DIR}]==] ENVIRONMENT [==[${GENZI_TEST_ENVIRONMENT}]==])
else()
  add_test(${target}_NOT_BUILT ${target}_NOT_BUILT)
endif()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()
