# The default config is compiled in, so the binary runs from anywhere.
set(GENZI_DEFAULT_CONFIG ${PROJECT_SOURCE_DIR}/configs/default.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GENZI_DEFAULT_CONFIG})
file(READ ${GENZI_DEFAULT_CONFIG} GENZI_DEFAULT_CONFIG_TEXT)
configure_file(default_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_config.cpp @ONLY)
# The demo's lighter config, compiled in for `genzi demo`.
set(GENZI_DEMO_CONFIG ${PROJECT_SOURCE_DIR}/configs/demo.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${GENZI_DEMO_CONFIG})
file(READ ${GENZI_DEMO_CONFIG} GENZI_DEMO_CONFIG_TEXT)
configure_file(demo_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/demo_config.cpp @ONLY)

genzi_module(core
  SOURCES
    error.cpp log.cpp progress.cpp atomic_file.cpp config.cpp color.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_config.cpp ${CMAKE_CURRENT_BINARY_DIR}/demo_config.cpp
    mapped_file.cpp ndarray.cpp npy.cpp npz.cpp safetensors.cpp image.cpp
  TORCH_SOURCES
    runtime.cpp tensor_io.cpp
  DEPS
    Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp spdlog::spdlog fmt::fmt
    opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::LIBZIP TBB::tbb Threads::Threads
)
target_compile_definitions(genzi_core PUBLIC GENZI_VERSION="${PROJECT_VERSION}")
