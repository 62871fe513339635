// genzi scene info FILE [--unit U] [--up A] [--json OUT]: load a scene as every other command would, and report
// what import made of it (size, materials, the unit and up axis it chose and why, bounds in file and world).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "genzi/core/atomic_file.h"
#include "genzi/scene/import.h"
#include "genzi/scene/scene_info.h"

namespace {

struct SceneInfoArgs {
  std::string file;
  genzi::scene::ImportOptions import;
  std::string json_path;
};

void run_scene_info(const SceneInfoArgs& args) {
  const genzi::scene::Scene scene = genzi::scene::load_scene(args.file, args.import);
  std::fputs(genzi::scene::scene_info_text(scene).c_str(), stdout);
  if (!args.json_path.empty()) {
    // File paths and material names need not be UTF-8; replace bad bytes rather than fail at the last step.
    const std::string text =
        genzi::scene::scene_info_json(scene).dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
    genzi::write_file_atomically(args.json_path, text + "\n");
    std::printf("wrote %s\n", args.json_path.c_str());
  }
}

}  // namespace

void add_scene_command(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "inspect scene files");
  scene->require_subcommand(1);
  auto args = std::make_shared<SceneInfoArgs>();
  CLI::App* info = scene->add_subcommand("info", "load a scene; report its size, unit, up axis and bounds");
  info->add_option("file", args->file, "scene file: glb, gltf, obj, ply, fbx, dae, stl, ...")->required();
  info->add_option("--unit", args->import.unit, "the file's length unit")
      ->check(CLI::IsMember({"auto", "m", "cm", "mm", "in"}))
      ->capture_default_str();
  info->add_option("--up", args->import.up, "the file's up axis")
      ->check(CLI::IsMember({"auto", "y", "z"}))
      ->capture_default_str();
  info->add_option("--json", args->json_path, "also write the report as JSON to this file");
  info->callback([args] { run_scene_info(*args); });
}
