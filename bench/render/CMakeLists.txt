add_executable(genzi_render_bench render_bench.cpp ${PROJECT_SOURCE_DIR}/tests/views/procedural_scene.cpp)
target_include_directories(genzi_render_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/views)
target_link_libraries(genzi_render_bench PRIVATE genzi_render genzi_views benchmark::benchmark)
