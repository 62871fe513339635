#include "cpu_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string_view>

namespace genzi::test {
namespace {

struct CpuInfo {
  std::string model;
  std::set<std::string> flags;
};

CpuInfo read_cpuinfo() {
  CpuInfo info;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string value = line.substr(std::min(line.size(), colon + 2));
    if (line.rfind("model name", 0) == 0 && info.model.empty()) info.model = value;
    if (line.rfind("flags", 0) == 0) {
      std::istringstream words(value);
      for (std::string flag; words >> flag;) info.flags.insert(flag);
      break;  // every core lists the same flags
    }
  }
  return info;
}

const CpuInfo& cpuinfo() {
  static const CpuInfo info = read_cpuinfo();
  return info;
}

// The oneDNN ISA cap, if any ("" when none is set).
std::string onednn_cap() {
  for (const char* name : {"ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA"})
    if (const char* value = std::getenv(name); value != nullptr && *value != '\0') return value;
  return "";
}

constexpr std::array<std::string_view, 13> kReportedFlags = {
    "avx",         "avx2",        "fma",         "f16c",     "avx512f",  "avx512bw", "avx512vl",
    "avx512dq",    "avx512_bf16", "avx512_fp16", "avx512_vnni", "amx_bf16", "amx_tile"};

// Logs the features once, before the first nn test, so that a tolerance failure can be read against them.
class CpuFeaturesLog : public ::testing::Environment {
 public:
  void SetUp() override { std::cout << "[ nn CPU   ] " << cpu_features_summary() << std::endl; }
};

[[maybe_unused]] ::testing::Environment* const kLog = ::testing::AddGlobalTestEnvironment(new CpuFeaturesLog);

}  // namespace

std::string cpu_features_summary() {
  std::string text = cpuinfo().model.empty() ? "unknown CPU" : cpuinfo().model;
  text += "; flags:";
  for (std::string_view flag : kReportedFlags)
    if (cpuinfo().flags.count(std::string(flag))) text.append(" ").append(flag);
  const std::string cap = onednn_cap();
  text.append("; oneDNN ISA cap: ").append(cap.empty() ? "none" : cap);
  text += bfloat16_products_through_onednn() ? "; libtorch's bfloat16 products go to oneDNN"
                                             : "; libtorch's bfloat16 products stay in ATen";
  return text;
}

bool bfloat16_products_through_onednn() {
  const auto has = [](const char* flag) { return cpuinfo().flags.count(flag) > 0; };
  return has("avx512bw") && has("avx512vl") && has("avx512dq");
}

}  // namespace genzi::test
