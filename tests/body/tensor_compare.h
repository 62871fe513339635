#pragma once
// Comparing tensors, and reading tensors out of an oracle's npz output, in the body tests.
#include <ATen/ATen.h>

#include <stdexcept>
#include <string>

#include "genzi/core/npy.h"
#include "genzi/core/tensor_io.h"

namespace genzi::test {

// Largest absolute elementwise difference, computed in double whatever the dtypes.
inline double max_abs(const at::Tensor& a, const at::Tensor& b) {
  return (a.to(at::kDouble) - b.to(at::kDouble)).abs().max().item<double>();
}

// archive[key] as a tensor; throws (failing the test) when the oracle did not write it.
inline at::Tensor member(const NpzArchive& archive, const std::string& key) {
  const auto it = archive.find(key);
  if (it == archive.end()) throw std::runtime_error("oracle output lacks " + key);
  return to_tensor(it->second);
}

}  // namespace genzi::test
