# genzi_export_tests: blocks per part.

# --- scene + human GLB ---
set(GENZI_EXPORT_TEST_SOURCES scene_glb_test.cpp)
# --- end scene + human GLB ---

# --- report page ---
list(APPEND GENZI_EXPORT_TEST_SOURCES report_html_test.cpp)
# --- end report page ---

genzi_test(export SOURCES ${GENZI_EXPORT_TEST_SOURCES})
