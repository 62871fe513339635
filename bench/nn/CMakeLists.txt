# Stable Diffusion speed and memory against diffusers: a measurement program, not a Google Benchmark, driven by
# bench/nn/run.sh (one measurement per process, so peak memory is per measurement).
add_executable(genzi_nn_bench nn_bench.cpp)
target_link_libraries(genzi_nn_bench PRIVATE genzi_nn genzi_imagine)
genzi_use_torch_pch(genzi_nn_bench SOURCES nn_bench.cpp)

# The 3×3 convolution by libtorch and by the Winograd path, on SD's shapes (a Google Benchmark).
add_executable(genzi_conv_bench conv_bench.cpp)
target_link_libraries(genzi_conv_bench PRIVATE genzi_nn benchmark::benchmark)
genzi_use_torch_pch(genzi_conv_bench SOURCES conv_bench.cpp)

# The blocked attention on SD's self-attention shapes, for several score budgets (a Google Benchmark).
add_executable(genzi_attention_bench attention_bench.cpp)
target_link_libraries(genzi_attention_bench PRIVATE genzi_nn benchmark::benchmark)
genzi_use_torch_pch(genzi_attention_bench SOURCES attention_bench.cpp)
