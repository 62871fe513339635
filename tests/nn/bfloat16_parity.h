#pragma once
// The bfloat16 parity rule for genzi's networks against diffusers and transformers run in bfloat16 (the weights cast
// with .to(torch.bfloat16), the inputs cast, no autocast) on the same Debian libtorch.
//
// Both sides round after every op, so any difference in what is computed, or in which order, grows through the
// layers to about bfloat16's own error (a few per cent of the output's scale on the tiny models). The rule allows
// two units in the last place at the output's scale, 2⁻⁷ · max(1, max |expected|), which is 1/10 or less of that.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace genzi::test {

inline void expect_bfloat16_parity(const at::Tensor& actual, const at::Tensor& expected, const std::string& what) {
  ASSERT_EQ(actual.scalar_type(), at::kBFloat16) << what;
  ASSERT_EQ(actual.sizes(), expected.sizes()) << what;
  const at::Tensor reference = expected.to(at::kFloat);
  const double error = (actual.to(at::kFloat) - reference).abs().max().item<double>();
  const double tolerance = std::max(1.0, reference.abs().max().item<double>()) / 128.0;
  EXPECT_LE(error, tolerance) << what << ": max abs difference " << error;
}

}  // namespace genzi::test
