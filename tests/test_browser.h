#pragma once
// Headless chromium for tests that check a page in a real browser (Debian's chromium; scripts/install-deps.sh
// installs it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "genzi/core/atomic_file.h"
#include "test_shell.h"

namespace genzi::test {

// The chromium on PATH, or "" when there is none.
inline std::string find_chromium() { return find_on_path({"chromium", "chromium-browser"}); }

inline std::string file_url(const std::filesystem::path& path) {
  std::string url = "file://";
  for (const char c : std::filesystem::absolute(path).string()) {
    if (c == ' ') url += "%20";
    else url += c;
  }
  return url;
}

// Runs headless chromium on a page; returns the dumped DOM (after the load event) and, if asked, a screenshot.
inline std::string run_chromium(const std::string& chromium, const std::filesystem::path& page, const std::filesystem::path& work,
                         const std::filesystem::path& screenshot = {}) {
  const std::filesystem::path dom = work / (page.stem().string() + ".dom.html");
  std::string command = "timeout 120 " + quoted(chromium) +
                        " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars"
                        " --no-first-run --window-size=1200,2000 --user-data-dir=" +
                        quoted((work / ("profile-" + page.stem().string())).string());
  if (!screenshot.empty()) command += " --screenshot=" + quoted(screenshot.string());
  command += " --dump-dom " + quoted(file_url(page)) + " > " + quoted(dom.string()) + " 2> " +
             quoted((work / (page.stem().string() + ".log")).string());
  const int rc = std::system(command.c_str());
  EXPECT_EQ(rc, 0) << command << "\n" << (std::filesystem::exists(work / (page.stem().string() + ".log")) ? read_file(work / (page.stem().string() + ".log")) : "");
  return std::filesystem::exists(dom) ? read_file(dom) : "";
}

}  // namespace genzi::test
