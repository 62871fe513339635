# Lifting benchmarks: blocks, one per part.

# --- self-penetration ---
add_executable(genzi_selfpen_bench self_penetration_bench.cpp)
target_link_libraries(genzi_selfpen_bench PRIVATE genzi_lift benchmark::benchmark_main)
genzi_use_torch_pch(genzi_selfpen_bench SOURCES self_penetration_bench.cpp)
# --- end self-penetration ---

# --- synthetic ground-truth benchmark ---
# A measurement run, not a Google Benchmark: genzi_lift_synthetic --json out.json [--body ...] [--cases ...].
add_executable(genzi_lift_synthetic lift_synthetic.cpp)
target_link_libraries(genzi_lift_synthetic PRIVATE genzi_lift genzi_cli)
# --- end synthetic ground-truth benchmark ---
