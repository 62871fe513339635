# genzi_body_tests: two blocks of test sources, one per part; each part edits only its own block.

# --- SMPL-X body model ---
set(GENZI_BODY_TEST_SOURCES
  synthetic_model.cpp
)
set(GENZI_BODY_TEST_TORCH_SOURCES
  rotations_test.cpp kinematic_chain_test.cpp skinning_weights_test.cpp lbs_test.cpp model_data_test.cpp body_model_test.cpp export_test.cpp parity_test.cpp
)
# --- end SMPL-X body model ---

# --- stand-in body generator ---
list(APPEND GENZI_BODY_TEST_SOURCES standin_test.cpp standin_vertex_order_test.cpp)
# genzi_standin_render OUT_DIR: the six posed renders in docs/standin/ (not run by ctest).
add_executable(genzi_standin_render standin_render.cpp)
target_link_libraries(genzi_standin_render PRIVATE genzi_body genzi_render opencv_core opencv_imgproc)
genzi_use_torch_pch(genzi_standin_render SOURCES standin_render.cpp)
# --- end stand-in body generator ---

# --- VPoser, keypoint tables, priors, initial values ---
list(APPEND GENZI_BODY_TEST_SOURCES keypoint_tables_test.cpp torch_pickle_test.cpp)
list(APPEND GENZI_BODY_TEST_TORCH_SOURCES vposer_test.cpp priors_test.cpp initial_state_test.cpp)
# --- end VPoser, keypoint tables, priors, initial values ---

genzi_test(body
  SOURCES ${GENZI_BODY_TEST_SOURCES}
  TORCH_SOURCES ${GENZI_BODY_TEST_TORCH_SOURCES}
)
# The smplx oracle (tests/oracle/smplx_parity.py) runs in the venv scripts/setup-oracles.sh builds; the
# parity tests fail, never skip, when it is missing.
target_compile_definitions(genzi_body_tests PRIVATE GENZI_ORACLE_PYTHON="${PROJECT_SOURCE_DIR}/.venv-oracles/bin/python")
