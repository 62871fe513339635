# genzi_pipeline_tests. generate_command_test runs `genzi generate` and `genzi demo` in process: cmd_generate.cpp
# is compiled in and the CLI helpers are linked.
genzi_test(pipeline
  SOURCES run_record_test.cpp ranking_test.cpp ${PROJECT_SOURCE_DIR}/apps/genzi/cmd_generate.cpp
  TORCH_SOURCES generate_test.cpp generate_command_test.cpp
  DEPS genzi_cli
)
