# Run with `cmake -P` after a test executable links: lists its GoogleTest cases and writes SUITES_FILE, a ctest
# script with one test per suite (`<binary> --gtest_filter=<Suite>.*`), and the variable GENZI_TEST_SUITES naming them.
# One process per suite instead of per case: starting a process that loads libtorch costs ~0.8 s (2 s under ASan)
# and the suites' shared fixtures (a generated stand-in body, tiny model folders) are built once per process.
#   TEST_EXECUTABLE  the test binary
#   SUITES_FILE      the ctest script to write
#   TEST_EXCLUDE     GoogleTest patterns (":"-separated) that no suite runs; may be empty
foreach(var TEST_EXECUTABLE SUITES_FILE)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "GenziTestSuites.cmake: ${var} is not set")
  endif()
endforeach()

execute_process(COMMAND "${TEST_EXECUTABLE}" --gtest_list_tests
  OUTPUT_VARIABLE listing ERROR_VARIABLE errors RESULT_VARIABLE status TIMEOUT 60)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${TEST_EXECUTABLE} --gtest_list_tests failed (${status}):\n${errors}")
endif()

# Suite lines start in the first column ("Suite." or "Prefix/Suite/0.  # TypeParam = ..."); cases are indented.
string(REGEX MATCHALL "\n[^ \n][^\n]*" suite_lines "\n${listing}")
set(script "")
set(suites "")
foreach(line IN LISTS suite_lines)
  if(NOT line MATCHES "^\n([^ ]+)\\.")
    message(FATAL_ERROR "${TEST_EXECUTABLE} --gtest_list_tests: unexpected line \"${line}\"")
  endif()
  set(suite "${CMAKE_MATCH_1}")
  set(filter "${suite}.*")
  if(TEST_EXCLUDE)
    string(APPEND filter "-${TEST_EXCLUDE}")
  endif()
  string(APPEND script "add_test([==[${suite}]==] [==[${TEST_EXECUTABLE}]==] [==[--gtest_filter=${filter}]==])\n")
  list(APPEND suites "${suite}")
endforeach()
if(suites STREQUAL "")
  message(FATAL_ERROR "${TEST_EXECUTABLE} --gtest_list_tests listed no test suite")
endif()
string(APPEND script "set(GENZI_TEST_SUITES [==[${suites}]==])\n")
file(WRITE "${SUITES_FILE}" "${script}")
