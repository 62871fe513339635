# genzi_eval_tests: hand-built values for each metric.
set(GENZI_EVAL_TEST_SOURCES
  physical_test.cpp pose_error_test.cpp roc_test.cpp
)

genzi_test(eval
  SOURCES ${GENZI_EVAL_TEST_SOURCES}
)
