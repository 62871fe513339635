#pragma once
// Running a `genzi` subcommand in process, as main() would: a genzi::Error escapes to the caller.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <string>
#include <vector>

namespace genzi::test {

// `add` registers the subcommand (e.g. add_fit_command); `name` is its name on the command line.
inline void run_command(void (*add)(CLI::App&), const std::string& name, std::vector<std::string> args) {
  CLI::App app;
  add(app);
  args.insert(args.begin(), name);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  app.parse(args);
}

}  // namespace genzi::test
