# Stable Diffusion speed and memory against diffusers: a measurement program, not a Google Benchmark, driven by
# bench/nn/run.sh (one measurement per process, so peak memory is per measurement).
add_executable(genzi_nn_bench nn_bench.cpp)
target_link_libraries(genzi_nn_bench PRIVATE genzi_nn genzi_imagine)
genzi_use_torch_pch(genzi_nn_bench SOURCES nn_bench.cpp)
