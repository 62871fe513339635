add_executable(genzi_views_bench views_bench.cpp ${PROJECT_SOURCE_DIR}/tests/views/procedural_scene.cpp)
target_include_directories(genzi_views_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/views)
target_link_libraries(genzi_views_bench PRIVATE genzi_views benchmark::benchmark)
