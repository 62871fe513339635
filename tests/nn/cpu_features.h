#pragma once
// The CPU features that decide which bfloat16 kernels libtorch runs, for the nn tests' log and for the bfloat16
// checks that hold only where genzi and the reference library run the same kernels.
#include <string>

namespace genzi::test {

// The CPU's model name, its vector and bfloat16 / float16 flags from /proc/cpuinfo, and any oneDNN ISA cap
// (DNNL_MAX_CPU_ISA, ONEDNN_MAX_CPU_ISA), on one line.
std::string cpu_features_summary();

// Whether libtorch sends bfloat16 matrix products to oneDNN here: torch 1.13 does so on CPUs with AVX-512 BW, VL
// and DQ (its mkldnn_bf16_device_check), whatever oneDNN's ISA cap. The reference's batched attention products then
// round otherwise than genzi's float32-summed ones, and the two drift apart by about bfloat16's own error (measured
// on an AVX-512 BF16 EPYC with the cap at AVX512_CORE and with ATen at AVX2: the same drift). On AVX2 CPUs both sides
// sum in float32 and agree to the last bit on the tiny models.
bool bfloat16_products_through_onednn();

}  // namespace genzi::test
