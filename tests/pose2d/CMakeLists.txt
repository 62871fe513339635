# genzi_pose2d_tests. The oracle tests run transformers' VitPoseImageProcessor and onnxruntime from the pose
# oracle venv (tests/oracle/requirements-pose.txt).
# pose2d_command_test runs `genzi pose2d` in process (genzi_commands is linked).
genzi_test(pose2d
  SOURCES person_box_test.cpp vitpose_processing_test.cpp mmpose_codec_test.cpp onnx_top_down_test.cpp
  TORCH_SOURCES estimator_test.cpp estimator_loader_test.cpp pose2d_command_test.cpp
  DEPS genzi_commands
)
target_compile_definitions(genzi_pose2d_tests PRIVATE GENZI_POSE_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles-pose/bin/python")
