# SMPL-X forward / backward on a full-size synthetic model built in C++ (tests/body/synthetic_model.cpp).
add_executable(genzi_body_bench body_bench.cpp ${PROJECT_SOURCE_DIR}/tests/body/synthetic_model.cpp)
target_include_directories(genzi_body_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/body)
target_link_libraries(genzi_body_bench PRIVATE genzi_body benchmark::benchmark)
genzi_use_torch_pch(genzi_body_bench SOURCES body_bench.cpp)
