#pragma once
// Replays the committed fuzz inputs of one libFuzzer target through its parser: every seed under
// fuzz/corpus/<target>/ must parse, and every saved crash input under fuzz/regressions/<target>/ must parse or
// throw genzi::Error (a crash or another exception fails the test).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "genzi/core/error.h"
#include "test_paths.h"

namespace genzi::test {

using ParseBytes = std::function<void(std::span<const std::uint8_t> bytes, const std::string& origin)>;

inline void replay_fuzz_inputs(const std::string& target, const ParseBytes& parse) {
  namespace fs = std::filesystem;
  const auto bytes_of = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
  };
  const fs::path fuzz = source_dir() / "fuzz";
  int seeds = 0;
  for (const auto& entry : fs::directory_iterator(fuzz / "corpus" / target)) {
    EXPECT_NO_THROW(parse(bytes_of(entry.path()), entry.path().string())) << entry.path();
    ++seeds;
  }
  EXPECT_GT(seeds, 0) << "no seeds for " << target;
  const fs::path regressions = fuzz / "regressions" / target;
  if (!fs::exists(regressions)) return;
  for (const auto& entry : fs::directory_iterator(regressions)) {
    try {
      parse(bytes_of(entry.path()), entry.path().string());
    } catch (const Error&) {
    }
  }
}

}  // namespace genzi::test
