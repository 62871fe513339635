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

# --- scene builder, built-in room ---------------------------------------------------------------
list(APPEND GENZI_SCENE_INDEX_TESTS
  builtin_room_test.cpp
)
# --- end scene builder, built-in room -----------------------------------------------------------

genzi_test(scene
  SOURCES ${GENZI_SCENE_IMPORT_TESTS} ${GENZI_SCENE_INDEX_TESTS}
  TORCH_SOURCES ${GENZI_SCENE_INDEX_TORCH_TESTS}
)

# --- scene builder, built-in room (its render check needs the renderer) -------------------------
target_link_libraries(genzi_scene_tests PRIVATE genzi_render)
# --- end scene builder, built-in room (render link) ---------------------------------------------
