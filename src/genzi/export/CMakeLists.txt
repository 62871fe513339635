# genzi_export: run outputs other modules do not write themselves (namespace genzi::exporting, as `export` is a
# C++ keyword). Blocks per part.

# --- scene + human GLB ---
set(GENZI_EXPORT_SOURCES scene_glb.cpp)
# --- end scene + human GLB ---

# --- report page ---
list(APPEND GENZI_EXPORT_SOURCES report_html.cpp)
# --- end report page ---

genzi_module(export
  SOURCES ${GENZI_EXPORT_SOURCES}
  DEPS genzi_scene genzi_core assimp::assimp
)
