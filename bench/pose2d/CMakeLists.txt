# ViTPose forward speed and memory against transformers: a measurement program, not a Google Benchmark, driven by
# bench/pose2d/run.sh (one measurement per process, so peak memory is per measurement).
add_executable(genzi_vitpose_bench vitpose_bench.cpp)
target_link_libraries(genzi_vitpose_bench PRIVATE genzi_nn)
genzi_use_torch_pch(genzi_vitpose_bench SOURCES vitpose_bench.cpp)
