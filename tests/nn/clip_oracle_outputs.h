#pragma once
// The transformers references of tests/oracle/clip_oracle.py, generated once per test run and shared by the
// CLIP tests (the script takes a few seconds).
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "genzi/core/tensor_io.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::test {

inline const std::filesystem::path& clip_oracle_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path out = scratch_dir("nn_clip_oracle");
    std::string quoted = "'";  // (built in steps: GCC 12 warns falsely on "'" + std::string&&)
    quoted += out.string();
    quoted += "'";
    run_oracle("clip_oracle.py", quoted, out);
    return out;
  }();
  return dir;
}

inline std::map<std::string, at::Tensor> clip_reference(const std::string& file) {
  return load_safetensors(clip_oracle_dir() / file);
}

inline double max_abs_difference(const at::Tensor& a, const at::Tensor& b) {
  EXPECT_EQ(a.sizes(), b.sizes());
  if (a.sizes() != b.sizes()) return 1e30;
  return (a.to(at::kDouble).cpu() - b.to(at::kDouble).cpu()).abs().max().item<double>();
}

}  // namespace genzi::test
