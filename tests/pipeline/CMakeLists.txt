# genzi_pipeline_tests. generate_command_test runs `genzi generate` and `genzi demo` in process
# (genzi_commands is linked). generate_real_mode_test makes tiny models with the oracles.
genzi_test(pipeline
  SOURCES run_record_test.cpp ranking_test.cpp
  TORCH_SOURCES generate_test.cpp generate_command_test.cpp generate_real_mode_test.cpp standin_in_smplx_test.cpp
  DEPS genzi_commands
)
target_compile_definitions(genzi_pipeline_tests PRIVATE GENZI_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles/bin/python"
  GENZI_POSE_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles-pose/bin/python")
