genzi_test(render
  SOURCES
    ../views/procedural_scene.cpp renderer_test.cpp silhouette_test.cpp
)
target_include_directories(genzi_render_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/views)
