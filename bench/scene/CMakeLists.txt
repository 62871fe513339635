# Scene benchmarks: RayIndex build and SDF build on a procedurally built 1 M-triangle room.
add_executable(genzi_scene_bench sdf_bench.cpp procedural_scene.cpp)
target_link_libraries(genzi_scene_bench PRIVATE genzi_scene benchmark::benchmark_main)
