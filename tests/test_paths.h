#pragma once
// Paths the tests read from and write to.
#include <filesystem>
#include <string>

namespace genzi::test {

// The project checkout (for configs/ and shipped data).
std::filesystem::path source_dir();
// The third-party scenes shipped with the repository (data/scenes, each with its ATTRIBUTION.txt).
std::filesystem::path scenes_dir();
// Files that only the tests read (tests/data: checkpoint key manifests, fixtures).
std::filesystem::path test_data_dir();
// This test process's own folder under the system temp dir: ctest runs each test in its own process, two at a
// time, so processes must never share (and clear) each other's scratch folders.
std::filesystem::path scratch_root();
// A fresh, empty folder for this test under scratch_root(), removed at the start of each use.
std::filesystem::path scratch_dir(const std::string& name);

}  // namespace genzi::test
