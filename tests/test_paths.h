#pragma once
// Paths the tests read from and write to.
#include <filesystem>
#include <string>

namespace genzi::test {

// The project checkout (for configs/ and shipped data).
std::filesystem::path source_dir();
// ../shared beside the checkout (third-party scenes, manifests); GENZI_SHARED_DIR overrides it.
std::filesystem::path shared_dir();
// A fresh, empty folder for this test (under the system temp dir), removed at the start of each use.
std::filesystem::path scratch_dir(const std::string& name);

}  // namespace genzi::test
