# genzi_scene. Two engineers own this file; each keeps to their own block of source lists.

# --- import, unit / up-axis normalisation, scene info -------------------------------------------
set(GENZI_SCENE_IMPORT_SOURCES
  mesh.cpp
  import.cpp
  assimp_scene.cpp
  assimp_materials.cpp
  normalize.cpp
  scene_info.cpp
)
# --- end import ---------------------------------------------------------------------------------

# --- ray index, SDF -----------------------------------------------------------------------------
set(GENZI_SCENE_INDEX_SOURCES
  ray_index.cpp
  line_crossings.cpp
  inside_test.cpp
  sdf.cpp
  sdf_build.cpp
  prox_sdf.cpp
)
set(GENZI_SCENE_INDEX_TORCH_SOURCES
  sdf_torch.cpp
)
# --- end ray index, SDF -------------------------------------------------------------------------

# --- local surface patch (views) ----------------------------------------------------------------
set(GENZI_SCENE_PATCH_SOURCES
  local_patch.cpp
)
# --- end local surface patch --------------------------------------------------------------------

# --- scene builder, built-in room -------------------------------------------------------------
set(GENZI_SCENE_BUILDER_SOURCES
  scene_builder.cpp
  builtin_room.cpp
)
# --- end scene builder, built-in room ---------------------------------------------------------

genzi_module(scene
  SOURCES ${GENZI_SCENE_IMPORT_SOURCES} ${GENZI_SCENE_INDEX_SOURCES} ${GENZI_SCENE_PATCH_SOURCES} ${GENZI_SCENE_BUILDER_SOURCES}
  TORCH_SOURCES ${GENZI_SCENE_INDEX_TORCH_SOURCES}
  DEPS genzi_core assimp::assimp embree TBB::tbb
)
