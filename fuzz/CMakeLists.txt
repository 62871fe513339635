# libFuzzer targets for the torch-free parsers. Configure with -DGENZI_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
# (and -DGENZI_BUILD_TESTS=OFF -DGENZI_BUILD_BENCH=OFF) and build only the fuzz_* targets: fuzz/run.sh
# does exactly that. Nothing here links torch or uses its precompiled header.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GENZI_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# genzi_core links torch (runtime.cpp), so the parsers and what they use are rebuilt here from the same
# sources, instrumented for coverage and the sanitizers.
set(core_dir ${PROJECT_SOURCE_DIR}/src/genzi/core)
add_library(genzi_fuzz_parsers STATIC
  ${core_dir}/error.cpp ${core_dir}/log.cpp ${core_dir}/atomic_file.cpp ${core_dir}/mapped_file.cpp
  ${core_dir}/ndarray.cpp ${core_dir}/npy.cpp ${core_dir}/npz.cpp ${core_dir}/safetensors.cpp
  ${core_dir}/config.cpp ${PROJECT_BINARY_DIR}/src/genzi/core/default_config.cpp)
target_include_directories(genzi_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(genzi_fuzz_parsers PUBLIC
  nlohmann_json::nlohmann_json yaml-cpp spdlog::spdlog fmt::fmt PkgConfig::LIBZIP Threads::Threads)
set(GENZI_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_compile_options(genzi_fuzz_parsers PUBLIC ${GENZI_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link -g)
target_link_options(genzi_fuzz_parsers PUBLIC ${GENZI_FUZZ_SANITIZERS})

# One executable per target; its name is fuzz_<target> and its seeds are in corpus/<target>/.
foreach(target safetensors_header parse_npy parse_npz npz_members config)
  add_executable(fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(fuzz_${target} PRIVATE genzi_fuzz_parsers)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
