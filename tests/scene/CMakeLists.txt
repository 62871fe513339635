# genzi_scene_tests. Two engineers own this file; each keeps to their own block of source lists.

# --- import, unit / up-axis normalisation, scene info -------------------------------------------
set(GENZI_SCENE_IMPORT_TESTS
  import_test.cpp
  normalize_test.cpp
  scene_writers.cpp
)
# --- end import ---------------------------------------------------------------------------------

# --- ray index, SDF -----------------------------------------------------------------------------
set(GENZI_SCENE_INDEX_TESTS
  test_shapes.cpp
  ray_index_test.cpp
  inside_test_test.cpp
  sdf_test.cpp
  prox_sdf_test.cpp
)
set(GENZI_SCENE_INDEX_TORCH_TESTS
  sdf_torch_test.cpp
)
# --- end ray index, SDF -------------------------------------------------------------------------

genzi_test(scene
  SOURCES ${GENZI_SCENE_IMPORT_TESTS} ${GENZI_SCENE_INDEX_TESTS}
  TORCH_SOURCES ${GENZI_SCENE_INDEX_TORCH_TESTS}
)
