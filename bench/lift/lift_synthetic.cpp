// genzi_lift_synthetic --json out.json [--body standin|PATH] [--cases NAME,NAME] [--scenes DIR]
// [--draws N] [--config F] [--set k=v]...: the lifting ground-truth benchmark as a plain measurement run (the same library
// call as `genzi bench lift`). Results go to bench/README.md by hand.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cli_common.h"
#include "genzi/core/error.h"
#include "genzi/core/runtime.h"
#include "genzi/lift/synthetic_benchmark.h"

int main(int argc, char** argv) {
  using namespace genzi;
  runtime::init(argc, argv);
  CLI::App app{"genzi lifting ground-truth benchmark"};
  std::string json_file, body = "standin", scenes_dir;
  std::vector<std::string> cases;
  int draws = 1;
  cli::ConfigFlags config_flags;
  app.add_option("--json", json_file, "output report (JSON)")->required();
  app.add_option("--body", body, "standin | an SMPL-X npz path");
  app.add_option("--cases", cases, "case name filters (substrings), comma separated")->delimiter(',');
  app.add_option("--scenes", scenes_dir, "folder of the third-party scenes");
  app.add_option("--draws", draws, "independent corruption draws per case (seeds)")->check(CLI::PositiveNumber);
  cli::add_config_flags(app, config_flags);
  CLI11_PARSE(app, argc, argv);
  try {
    const Config config = cli::resolve_config(config_flags);
    lift::BenchmarkOptions options;
    options.body = body;
    options.case_filters = cases;
    options.scenes_dir = scenes_dir.empty() ? lift::default_scenes_dir() : std::filesystem::path(scenes_dir);
    options.corruption.seed = std::uint64_t(config.integer("seed"));
    options.draws = draws;
    const lift::BenchmarkReport report = lift::run_lift_benchmark(config, options);
    lift::write_benchmark_json(json_file, report);
    std::fputs(lift::benchmark_table(report).c_str(), stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "genzi_lift_synthetic: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
