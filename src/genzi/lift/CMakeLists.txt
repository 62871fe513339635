# genzi_lift: blocks of sources, one per part; each part edits only its own block.

# --- terms, schedule, projection, energies ---
set(GENZI_LIFT_SOURCES
  terms.cpp schedule.cpp
)
set(GENZI_LIFT_TORCH_SOURCES
  projection.cpp energies.cpp
)
# --- end terms, schedule, projection, energies ---

# --- self-penetration ---
list(APPEND GENZI_LIFT_SOURCES triangle_intersection.cpp box_pairs.cpp self_collision_detect.cpp)
list(APPEND GENZI_LIFT_TORCH_SOURCES self_penetration.cpp cone_penalty_cpu.cpp)
# --- end self-penetration ---

# --- keypoints, fit outputs, overlays ---
list(APPEND GENZI_LIFT_SOURCES keypoints.cpp skeleton_overlay.cpp triangulation.cpp)
list(APPEND GENZI_LIFT_TORCH_SOURCES fit_outputs.cpp)
# --- end keypoints, fit outputs, overlays ---

# --- the fit ---
list(APPEND GENZI_LIFT_TORCH_SOURCES fit_options.cpp fit.cpp fit_setup.cpp)
# --- end the fit ---

# --- placement ---
list(APPEND GENZI_LIFT_TORCH_SOURCES placement.cpp)
# --- end placement ---

# --- synthetic ground-truth benchmark ---
list(APPEND GENZI_LIFT_SOURCES synthetic_poses.cpp synthetic_observations.cpp)
list(APPEND GENZI_LIFT_TORCH_SOURCES synthetic_cases.cpp synthetic_benchmark.cpp)
# --- end synthetic ground-truth benchmark ---

genzi_module(lift
  SOURCES ${GENZI_LIFT_SOURCES}
  TORCH_SOURCES ${GENZI_LIFT_TORCH_SOURCES}
  DEPS genzi_body genzi_scene genzi_views genzi_render genzi_eval
)

# The benchmark's third-party scenes ship with the repository (data/scenes); the binary finds them there.
set_source_files_properties(synthetic_benchmark.cpp PROPERTIES
  COMPILE_DEFINITIONS GENZI_SHIPPED_SCENES_DIR="${PROJECT_SOURCE_DIR}/data/scenes")
