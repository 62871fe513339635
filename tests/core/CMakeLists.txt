genzi_test(core
  SOURCES
    config_test.cpp error_test.cpp atomic_file_test.cpp
    npy_test.cpp npz_test.cpp safetensors_test.cpp image_test.cpp
  TORCH_SOURCES
    tensor_io_test.cpp
)
