# genzi_nn_tests: blocks of test sources, one per part; each part edits only its own block.
# The parity tests run the Python references (tests/oracle/*.py) in the venv scripts/setup-oracles.sh builds;
# they fail, never skip, when it is missing.

# --- model folders, weights, layers, attention ---
set(GENZI_NN_TEST_SOURCES
  json_config_test.cpp model_folder_test.cpp cpu_features.cpp
)
set(GENZI_NN_TEST_TORCH_SOURCES
  weights_test.cpp winograd_conv_test.cpp attention_test.cpp
)
# --- end model folders, weights, layers, attention ---

# --- Hugging Face cache ---
list(APPEND GENZI_NN_TEST_SOURCES hf_cache_test.cpp)
# --- end Hugging Face cache ---

# --- CLIP tokenizer ---
list(APPEND GENZI_NN_TEST_SOURCES clip_tokenizer_test.cpp)
# --- end CLIP tokenizer ---

# --- schedulers ---
list(APPEND GENZI_NN_TEST_TORCH_SOURCES scheduler_test.cpp)
# --- end schedulers ---

# --- CLIP text and vision ---
list(APPEND GENZI_NN_TEST_TORCH_SOURCES
  clip_model_test.cpp clip_text_model_test.cpp clip_image_processor_test.cpp clip_scorer_test.cpp
)
# clip_score_command_test runs `genzi clip-score` in process.
list(APPEND GENZI_NN_TEST_TORCH_SOURCES clip_score_command_test.cpp)
# --- end CLIP text and vision ---

# --- UNet ---
list(APPEND GENZI_NN_TEST_TORCH_SOURCES unet_2d_condition_test.cpp)
# --- end UNet ---

# --- VAE ---
list(APPEND GENZI_NN_TEST_TORCH_SOURCES autoencoder_kl_test.cpp)
# --- end VAE ---

# --- model check ---
# model_check_test runs `genzi models check` in process (genzi_commands is linked).
list(APPEND GENZI_NN_TEST_TORCH_SOURCES model_check_test.cpp)
# --- end model check ---

# --- inpainting pipeline ---
list(APPEND GENZI_NN_TEST_TORCH_SOURCES sd_inpaint_pipeline_test.cpp)
# --- end inpainting pipeline ---

# --- ViTPose ---
list(APPEND GENZI_NN_TEST_TORCH_SOURCES vitpose_test.cpp)
# --- end ViTPose ---

genzi_test(nn
  SOURCES ${GENZI_NN_TEST_SOURCES}
  TORCH_SOURCES ${GENZI_NN_TEST_TORCH_SOURCES}
  DEPS genzi_commands
)
target_compile_definitions(genzi_nn_tests PRIVATE GENZI_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles/bin/python"
  GENZI_POSE_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles-pose/bin/python")
