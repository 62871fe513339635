// genzi views --scene F --at x,y,z --out DIR [--unit U --up A] [--config F] [--set k=v]... [--eyes FILE.json]:
// choose the cameras that see an interaction point (reference spec 2) and render them. Writes DIR/view_NNN.png
// (RGB), DIR/depth_NNN.npy (float32 H x W, metres along the view axis, 0 on background), DIR/config.yaml and, last,
// DIR/views.json. Every input is checked before anything is written; views.json appears only when all else is in
// place, so a folder with a views.json is complete.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "genzi/core/error.h"
#include "genzi/core/image.h"
#include "genzi/core/log.h"
#include "genzi/core/npy.h"
#include "genzi/core/progress.h"
#include "genzi/render/renderer.h"
#include "genzi/scene/import.h"
#include "genzi/scene/ray_index.h"
#include "genzi/views/select.h"
#include "genzi/views/views_json.h"

namespace {

namespace fs = std::filesystem;
using namespace genzi;

struct ViewsArgs {
  std::string scene_file;
  std::string at;
  std::string out_dir;
  std::string unit;  // empty: the config's scene.unit
  std::string up;    // empty: the config's scene.up
  std::string eyes_file;
  cli::ConfigFlags config;
};

std::string numbered(const char* stem, int id, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%03d%s", stem, id, extension);
  return name;
}

// Files of an earlier run that this one does not replace would mix two selections in one folder.
void remove_stale_outputs(const fs::path& dir, std::size_t kept) {
  std::error_code ignored;
  fs::remove(dir / "views.json", ignored);
  for (int id = int(kept);; ++id) {
    const bool png = fs::remove(dir / numbered("view", id, ".png"), ignored);
    const bool npy = fs::remove(dir / numbered("depth", id, ".npy"), ignored);
    if (!png && !npy) break;
  }
}

void run_views(const ViewsArgs& args) {
  Config config = cli::resolve_config(args.config);
  if (!args.unit.empty()) config.set("scene.unit", args.unit, "--unit");
  if (!args.up.empty()) config.set("scene.up", args.up, "--up");
  const scene::ImportOptions import{.unit = config.text("scene.unit"), .up = config.text("scene.up")};
  scene::validate(import);
  const views::ViewOptions options = views::ViewOptions::from_config(config);
  const render::RenderSettings settings = render::RenderSettings::from_config(config);
  const Eigen::Vector3d at = cli::parse_vec3(args.at, "--at");

  const scene::Scene scene = scene::load_scene(args.scene_file, import);
  const scene::RayIndex index(scene.mesh);
  const views::ViewSet set =
      args.eyes_file.empty()
          ? views::select_views(scene, index, at, options)
          : views::views_from_eyes(scene, index, at, views::read_eyes_json(args.eyes_file, scene.normalization), options);

  const fs::path dir = args.out_dir;
  fs::create_directories(dir);
  remove_stale_outputs(dir, set.views.size());
  const render::Renderer renderer(index, {render::Appearance::of_scene(scene)});
  {
    Progress progress("rendering views", std::int64_t(set.views.size()));
    for (const views::View& view : set.views) {
      const render::RenderOutput out = renderer.render(view.camera, settings);
      write_image(dir / numbered("view", view.id, ".png"), out.rgb);
      write_npy(dir / numbered("depth", view.id, ".npy"),
                NdArray::from_floats({out.depth.height, out.depth.width}, out.depth.data));
      progress.advance();
    }
  }
  config.write(dir / "config.yaml");
  views::write_views_json(dir / "views.json", set);

  for (const views::View& view : set.views) {
    const Eigen::Vector3d& e = view.camera.eye;
    const std::string ratio = view.visibility_ratio ? std::to_string(*view.visibility_ratio) : std::string("n/a");
    std::printf("view %03d: eye (%.3f, %.3f, %.3f) m, visibility %s\n", view.id, e.x(), e.y(), e.z(), ratio.c_str());
  }
  std::printf("wrote %zu views to %s\n", set.views.size(), (dir / "views.json").string().c_str());
}

}  // namespace

void add_views_command(CLI::App& app) {
  auto args = std::make_shared<ViewsArgs>();
  CLI::App* views = app.add_subcommand("views", "choose and render the camera views that see an interaction point");
  views->add_option("--scene", args->scene_file, "scene file (glb, gltf, obj, ply, fbx, ...)")->required()->check(CLI::ExistingFile);
  views->add_option("--at", args->at, "the interaction point x,y,z in the scene file's own coordinates and units")->required();
  views->add_option("--out", args->out_dir, "output folder")->required();
  views->add_option("--unit", args->unit, "the file's length unit (default: config scene.unit)")
      ->check(CLI::IsMember({"auto", "m", "cm", "mm", "in"}));
  views->add_option("--up", args->up, "the file's up axis (default: config scene.up)")->check(CLI::IsMember({"auto", "y", "z"}));
  views->add_option("--eyes", args->eyes_file,
                    "JSON {\"eyes\": [[x,y,z], ...], \"frame\": \"file\"|\"world\"}: use these eyes, skip the ranking")
      ->check(CLI::ExistingFile);
  cli::add_config_flags(*views, args->config);
  views->callback([args] { run_views(*args); });
}
