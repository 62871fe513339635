// genzi bench lift --json out.json [--body standin|PATH] [--cases NAME,NAME] [--scenes DIR] [--no-ablation]
// [--draws N] [--config F] [--set k=v]...: the lifting ground-truth benchmark (lift/synthetic_benchmark.h). Prints one line per
// case and the summary, and writes the whole report as JSON.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "genzi/lift/synthetic_benchmark.h"

namespace {

using namespace genzi;

struct BenchLiftArgs {
  std::string json_file;
  std::string body = "standin";
  std::vector<std::string> cases;
  std::string scenes_dir;
  int draws = 1;
  bool no_ablation = false;
  cli::ConfigFlags config;
};

void run_bench_lift(const BenchLiftArgs& args) {
  const Config config = cli::resolve_config(args.config);
  lift::BenchmarkOptions options;
  options.body = args.body;
  options.case_filters = args.cases;
  options.scenes_dir = args.scenes_dir.empty() ? lift::default_scenes_dir() : std::filesystem::path(args.scenes_dir);
  options.corruption.seed = std::uint64_t(config.integer("seed"));
  options.draws = args.draws;
  options.fixed_weight_ablation = !args.no_ablation;
  const lift::BenchmarkReport report = lift::run_lift_benchmark(config, options);
  lift::write_benchmark_json(args.json_file, report);
  std::fputs(lift::benchmark_table(report).c_str(), stdout);
  std::printf("wrote %s\n", args.json_file.c_str());
}

}  // namespace

void add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "measurement runs");
  bench->require_subcommand(1);
  auto args = std::make_shared<BenchLiftArgs>();
  CLI::App* lift = bench->add_subcommand("lift", "the lifting ground-truth benchmark on synthetic keypoints");
  lift->add_option("--json", args->json_file, "output report (JSON)")->required();
  lift->add_option("--body", args->body, "standin | an SMPL-X npz path");
  lift->add_option("--cases", args->cases, "case name filters (substrings), comma separated")->delimiter(',');
  lift->add_option("--scenes", args->scenes_dir, "folder of the third-party scenes (default: the repository's data/scenes)");
  lift->add_option("--draws", args->draws, "independent corruption draws per case (seeds), each fitted")
      ->check(CLI::PositiveNumber);
  lift->add_flag("--no-ablation", args->no_ablation, "skip the fixed-view-weight fits");
  cli::add_config_flags(*lift, args->config);
  lift->callback([args] { run_bench_lift(*args); });
}
