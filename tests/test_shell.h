#pragma once
// Running the external tools the tests check genzi against (oracle venvs, node, Blender, chromium) through the
// shell: finding them on PATH, quoting paths, and keeping what they print in a log for the failure message.
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>

#include "genzi/core/atomic_file.h"

namespace genzi::test {

// The first of `names` found in a PATH folder, as a full path, or "" when there is none.
inline std::string find_on_path(std::initializer_list<const char*> names) {
  const char* path_env = std::getenv("PATH");
  std::istringstream dirs(path_env == nullptr ? "/usr/bin" : path_env);
  for (std::string dir; std::getline(dirs, dir, ':');)
    for (const char* name : names)
      if (!dir.empty() && std::filesystem::exists(std::filesystem::path(dir) / name))
        return (std::filesystem::path(dir) / name).string();
  return "";
}

// For the shell: the tests' paths hold no single quotes.
inline std::string quoted(const std::string& text) { return "'" + text + "'"; }

struct ShellRun {
  int status = 0;      // std::system's: 0 when the command exited 0
  std::string output;  // what it printed (stdout and stderr), or "(no output)"
};

// Runs `command` with stdout and stderr into `log`.
inline ShellRun run_logged(const std::string& command, const std::filesystem::path& log) {
  const int status = std::system((command + " > " + quoted(log.string()) + " 2>&1").c_str());
  return {status, std::filesystem::exists(log) ? read_file(log) : "(no output)"};
}

}  // namespace genzi::test
