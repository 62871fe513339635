// genzi sdf --scene F --at x,y,z --out DIR [--box 4,4,3] [--voxel 0.02] [--unit U --up A] [--config F]
// [--set k=v]...: build the signed distance field of a local box around an interaction point (sdf_build.h) and
// write it in the PROX format, world frame: DIR/config.yaml, DIR/sdf_sdf.npy and, last, DIR/sdf.json (so a folder
// with an sdf.json is complete). --at is in the scene file's own coordinates and units, as a viewer shows them.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "genzi/core/error.h"
#include "genzi/scene/import.h"
#include "genzi/scene/prox_sdf.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"

namespace {

namespace fs = std::filesystem;
using namespace genzi;

struct SdfArgs {
  std::string scene_file;
  std::string at;
  std::string out_dir;
  std::string box;    // empty: the config's sdf.box_size
  std::string voxel;  // empty: the config's sdf.voxel_size
  std::string unit;   // empty: the config's scene.unit
  std::string up;     // empty: the config's scene.up
  cli::ConfigFlags config;
};

std::string yaml_list(const Eigen::Vector3d& v) {
  char text[96];
  std::snprintf(text, sizeof text, "[%.17g, %.17g, %.17g]", v.x(), v.y(), v.z());
  return text;
}

void run_sdf(const SdfArgs& args) {
  Config config = cli::resolve_config(args.config);
  if (!args.unit.empty()) config.set("scene.unit", args.unit, "--unit");
  if (!args.up.empty()) config.set("scene.up", args.up, "--up");
  // The flags go through the config, so config.yaml records what was used.
  if (!args.box.empty()) config.set("sdf.box_size", yaml_list(cli::parse_vec3(args.box, "--box")), "--box");
  if (!args.voxel.empty()) config.set("sdf.voxel_size", args.voxel, "--voxel");
  const scene::ImportOptions import{.unit = config.text("scene.unit"), .up = config.text("scene.up")};
  scene::validate(import);
  const std::vector<double> box_list = config.numbers("sdf.box_size");
  if (box_list.size() != 3) {
    throw Error("the SDF box needs three sizes", {.field = "sdf.box_size", .value = std::to_string(box_list.size()) + " values",
                                                 .expected = "[x, y, z] (metres)"});
  }
  const Eigen::Vector3d box(box_list[0], box_list[1], box_list[2]);
  const double voxel = config.number("sdf.voxel_size");
  const scene::SignMethod sign = scene::parse_sign_method(config.text("sdf.sign"));
  const float reach = static_cast<float>(config.number("sdf.sign_reach"));
  const Eigen::Vector3d at_file = cli::parse_vec3(args.at, "--at");

  const scene::Scene scene = scene::load_scene(args.scene_file, import);
  const Eigen::Vector3d at = scene.normalization.to_world(at_file);
  const scene::RayIndex index(scene.mesh);
  const auto start = std::chrono::steady_clock::now();
  const scene::SdfGrid grid = scene::build_sdf(index, at, box, voxel, sign, reach);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const fs::path dir = args.out_dir;
  fs::create_directories(dir);
  std::error_code ignored;
  fs::remove(dir / "sdf.json", ignored);  // an earlier run's json must not vouch for a half-written folder
  config.write(dir / "config.yaml");
  scene::write_prox_sdf(dir, "sdf", grid);

  std::size_t inside = 0;
  for (float v : grid.values) inside += v < 0.f ? 1 : 0;
  std::printf("sdf: %d x %d x %d nodes, %.4g m apart, around (%.3f, %.3f, %.3f) m (world), built in %.2f s\n",
              grid.dim_x, grid.dim_y, grid.dim_z, voxel, at.x(), at.y(), at.z(), seconds);
  std::printf("box: min (%.3f, %.3f, %.3f), max (%.3f, %.3f, %.3f) m; %.1f%% of the nodes inside geometry\n",
              grid.min.x(), grid.min.y(), grid.min.z(), grid.max.x(), grid.max.y(), grid.max.z(),
              100.0 * static_cast<double>(inside) / static_cast<double>(grid.num_voxels()));
  std::printf("wrote %s\n", (dir / "sdf.json").string().c_str());
}

}  // namespace

void add_sdf_command(CLI::App& app) {
  auto args = std::make_shared<SdfArgs>();
  CLI::App* sdf = app.add_subcommand("sdf", "build the signed distance field of a box around an interaction point");
  sdf->add_option("--scene", args->scene_file, "scene file (glb, gltf, obj, ply, fbx, ...)")->required()->check(CLI::ExistingFile);
  sdf->add_option("--at", args->at, "the box centre x,y,z in the scene file's own coordinates and units")->required();
  sdf->add_option("--out", args->out_dir, "output folder (sdf.json, sdf_sdf.npy, config.yaml)")->required();
  sdf->add_option("--box", args->box, "box size x,y,z in metres (default: config sdf.box_size)");
  sdf->add_option("--voxel", args->voxel, "node spacing in metres (default: config sdf.voxel_size)");
  sdf->add_option("--unit", args->unit, "the file's length unit (default: config scene.unit)")
      ->check(CLI::IsMember({"auto", "m", "cm", "mm", "in"}));
  sdf->add_option("--up", args->up, "the file's up axis (default: config scene.up)")->check(CLI::IsMember({"auto", "y", "z"}));
  cli::add_config_flags(*sdf, args->config);
  sdf->callback([args] { run_sdf(*args); });
}
