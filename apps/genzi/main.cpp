// The genzi command line: parse, call, print. Errors are caught once, here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/core/runtime.h"

int main(int argc, char** argv) {
  genzi::runtime::init(argc, argv);
  CLI::App app{"genzi: zero-shot 3D human-scene interaction generation"};
  app.set_version_flag("--version", GENZI_VERSION);
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "debug | info | warn | error");
  add_scene_command(app);
  add_views_command(app);
  add_sdf_command(app);
  add_body_command(app);
  add_fit_command(app);
  add_bench_command(app);
  add_generate_command(app);
  add_demo_command(app);
  add_models_command(app);
  add_inpaint_command(app);
  add_clip_score_command(app);
  add_pose2d_command(app);
  app.parse_complete_callback([&] { genzi::log::set_level(genzi::log::parse_level(log_level)); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const genzi::Error& e) {
    std::fprintf(stderr, "genzi: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "genzi: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
