# genzi_lift_tests: blocks of test sources, one per part; each part edits only its own block.

# --- terms, schedule, projection, energies ---
set(GENZI_LIFT_TEST_SOURCES
  terms_test.cpp schedule_test.cpp
)
set(GENZI_LIFT_TEST_TORCH_SOURCES
  projection_test.cpp energies_test.cpp
)
# --- end terms, schedule, projection, energies ---

# --- self-penetration ---
list(APPEND GENZI_LIFT_TEST_SOURCES triangle_intersection_test.cpp box_pairs_test.cpp self_collision_detect_test.cpp)
list(APPEND GENZI_LIFT_TEST_TORCH_SOURCES self_penetration_test.cpp)
# --- end self-penetration ---

# --- keypoints, fit outputs, overlays ---
# fit_command_test runs `genzi fit` in process, as tests/views does for `genzi views` (genzi_commands, DEPS below).
list(APPEND GENZI_LIFT_TEST_SOURCES keypoints_test.cpp skeleton_overlay_test.cpp ${PROJECT_SOURCE_DIR}/tests/body/synthetic_model.cpp)
list(APPEND GENZI_LIFT_TEST_TORCH_SOURCES fit_outputs_test.cpp fit_command_test.cpp)
# --- end keypoints, fit outputs, overlays ---

# --- the fit ---
list(APPEND GENZI_LIFT_TEST_TORCH_SOURCES fit_test.cpp triangulation_test.cpp)
# --- end the fit ---

# --- placement ---
list(APPEND GENZI_LIFT_TEST_TORCH_SOURCES placement_test.cpp)
# --- end placement ---

# --- synthetic ground-truth benchmark ---
list(APPEND GENZI_LIFT_TEST_TORCH_SOURCES synthetic_test.cpp)
# --- end synthetic ground-truth benchmark ---

genzi_test(lift
  SOURCES ${GENZI_LIFT_TEST_SOURCES}
  TORCH_SOURCES ${GENZI_LIFT_TEST_TORCH_SOURCES}
  DEPS genzi_commands
)
