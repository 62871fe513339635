# genzi_imagine_tests: blocks per part.

# --- interaction templates ---
set(GENZI_IMAGINE_TEST_SOURCES interaction_templates_test.cpp)
set(GENZI_IMAGINE_TEST_TORCH_SOURCES pose_library_test.cpp)
# --- end interaction templates ---

# --- template source ---
list(APPEND GENZI_IMAGINE_TEST_TORCH_SOURCES template_source_test.cpp)
list(APPEND GENZI_IMAGINE_TEST_SOURCES ascent_direction_test.cpp)
# --- end template source ---

# --- diffusion inpainting ---
list(APPEND GENZI_IMAGINE_TEST_TORCH_SOURCES dynamic_mask_test.cpp dynamic_mask_observer_test.cpp
  inpaint_masks_test.cpp diffusion_inpainter_test.cpp diffusion_source_test.cpp)
# inpaint_command_test runs `genzi inpaint` in process (genzi_commands is linked).
list(APPEND GENZI_IMAGINE_TEST_TORCH_SOURCES inpaint_command_test.cpp)
# --- end diffusion inpainting ---

genzi_test(imagine
  SOURCES ${GENZI_IMAGINE_TEST_SOURCES}
  TORCH_SOURCES ${GENZI_IMAGINE_TEST_TORCH_SOURCES}
  DEPS genzi_commands
)
target_compile_definitions(genzi_imagine_tests PRIVATE GENZI_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles/bin/python")
