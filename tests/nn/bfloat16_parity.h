#pragma once
// The bfloat16 rules for genzi's networks against diffusers and transformers run in bfloat16 (the weights cast with
// .to(torch.bfloat16), the inputs cast, no autocast) on the same libtorch.
//
// Both sides round after every op, so any difference in what is computed, or in which order, or in the CPU kernels
// that compute it (on AVX-512 CPUs libtorch sends the reference's bfloat16 products to oneDNN, cpu_features.h),
// grows through the layers to about bfloat16's own error. Two rules follow:
//  - accuracy, on every machine: genzi's bfloat16 result is measured against the exact result it approximates (the
//    oracle's float32 run of the same bfloat16-rounded weights and inputs, `*_bf16_exact`), and may be off by at
//    most twice the reference library's own bfloat16 error on this machine, plus one unit in the last place at the
//    output's scale (2⁻⁸ · max(1, max |exact|)). The reference's error is the format's error on this model and CPU,
//    so the rule holds whichever kernels run, and a genzi bfloat16 path that loses accuracy still fails it.
//  - same kernels, only where both sides are known to run them (bfloat16 products in ATen, cpu_features.h):
//    within two units in the last place of the reference's own bfloat16 output (2⁻⁷ · max(1, max |expected|));
//    on AVX2 they agree to the last bit. This is the stricter check that found the attention's extra rounding.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "cpu_features.h"

namespace genzi::test {

inline void expect_bfloat16_accuracy(const at::Tensor& actual, const at::Tensor& reference, const at::Tensor& exact,
                                     const std::string& what) {
  ASSERT_EQ(actual.scalar_type(), at::kBFloat16) << what;
  ASSERT_EQ(actual.sizes(), exact.sizes()) << what;
  ASSERT_EQ(reference.sizes(), exact.sizes()) << what;
  const at::Tensor truth = exact.to(at::kFloat);
  const double error = (actual.to(at::kFloat) - truth).abs().max().item<double>();
  const double reference_error = (reference.to(at::kFloat) - truth).abs().max().item<double>();
  const double ulp = std::max(1.0, truth.abs().max().item<double>()) / 256.0;
  EXPECT_LE(error, 2.0 * reference_error + ulp)
      << what << ": genzi's bfloat16 error " << error << " against the float32 result, the reference's "
      << reference_error << " (" << cpu_features_summary() << ")";
}

inline void expect_bfloat16_same_kernels(const at::Tensor& actual, const at::Tensor& expected, const std::string& what) {
  ASSERT_EQ(actual.scalar_type(), at::kBFloat16) << what;
  ASSERT_EQ(actual.sizes(), expected.sizes()) << what;
  const at::Tensor reference = expected.to(at::kFloat);
  const double error = (actual.to(at::kFloat) - reference).abs().max().item<double>();
  const double tolerance = std::max(1.0, reference.abs().max().item<double>()) / 128.0;
  EXPECT_LE(error, tolerance) << what << ": max abs difference " << error;
}

}  // namespace genzi::test

// Skips a same-kernels test where libtorch sends bfloat16 products to oneDNN (the accuracy test still runs there).
#define GENZI_SKIP_UNLESS_SAME_BFLOAT16_KERNELS()                                                            \
  do {                                                                                                       \
    if (::genzi::test::bfloat16_products_through_onednn())                                                   \
      GTEST_SKIP() << "oneDNN bfloat16 products here (" << ::genzi::test::cpu_features_summary()            \
                   << "): the reference's kernels differ from genzi's; the accuracy rule is checked instead"; \
  } while (false)
