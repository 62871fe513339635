#include "genzi/pipeline/results.h"

#include <torch/types.h>

#include <fmt/format.h>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/export/scene_glb.h"
#include "genzi/lift/fit_outputs.h"
#include "genzi/lift/fit_setup.h"
#include "genzi/pipeline/hypothesis_fit.h"
#include "genzi/pipeline/ranking.h"
#include "genzi/render/silhouette.h"

namespace genzi::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* const kCopiedFiles[] = {"smplx.npz", "smplx.json", "smplx_blender.npz", "params_state.json", "human.obj", "human.ply"};

json write_one(const RunContext& c, const json& summary, int rank, const fs::path& results_dir) {
  const std::string name = fmt::format("rank_{:02d}", rank);
  const fs::path final_dir = results_dir / name;
  const fs::path temp_dir = results_dir / ("." + name + ".partial");
  fs::remove_all(temp_dir);
  fs::create_directories(temp_dir);
  const fs::path fit_dir = results_dir.parent_path() / summary.at("dir").get<std::string>();

  json files = json::object();
  for (const char* file : kCopiedFiles) {
    require(fs::exists(fit_dir / file), "a fitted hypothesis is missing an output",
            {.file = (fit_dir / file).string(), .expected = "the files of lift/fit_outputs.h"});
    fs::copy_file(fit_dir / file, temp_dir / file, fs::copy_options::overwrite_existing);
    files[file] = "results/" + name + "/" + file;
  }

  const lift::FitState state = read_hypothesis_state(results_dir.parent_path(), summary);
  const body::BodyOutput body = lift::state_body(*c.model, c.vposer_ptr(), state);
  const scene::TriangleMesh mesh = lift::body_triangle_mesh(body.vertices[0], *c.model);

  exporting::HumanMesh human{.name = "human", .vertices = mesh.positions, .faces = mesh.faces};
  exporting::write_scene_with_humans_glb(temp_dir / "scene_with_human.glb", *c.scene, {human});
  files["scene_with_human.glb"] = "results/" + name + "/scene_with_human.glb";

  const scene::RayIndex body_index(mesh);
  json renders = json::array();
  for (const views::View& view : c.views.views) {
    const render::RenderOutput out = render::render_with_body(*c.renderer, body_index, view.camera, c.render);
    const std::string file = fmt::format("render_{:03d}.png", view.id);
    write_image(temp_dir / file, out.rgb);
    renders.push_back("results/" + name + "/" + file);
  }

  json metrics = summary.at("metrics");
  metrics["rank"] = rank;
  const std::vector<Eigen::Vector3d> pelvis = lift::joint_list(body.joints[0], 1);
  metrics["pelvis_world"] = {pelvis[0].x(), pelvis[0].y(), pelvis[0].z()};
  metrics["source"] = summary.at("dir");
  metrics["ranking"] = {{"method", kFitRanking}, {"formula", kFitRankingFormula}};
  json weights = json::array();
  const std::vector<int> ids = summary.at("views").get<std::vector<int>>();
  const std::vector<double> w = summary.at("view_weights").get<std::vector<double>>();
  for (std::size_t i = 0; i < ids.size() && i < w.size(); ++i) weights.push_back({{"view", ids[i]}, {"weight", w[i]}});
  metrics["view_weights"] = weights;
  write_file_atomically(temp_dir / "metrics.json", metrics.dump(1) + "\n");
  files["metrics.json"] = "results/" + name + "/metrics.json";

  fs::remove_all(final_dir);
  fs::rename(temp_dir, final_dir);
  return {{"rank", rank}, {"dir", "results/" + name}, {"source", summary.at("dir")}, {"renders", renders},
          {"files", files}, {"metrics", metrics}};
}

}  // namespace

json write_results(const RunContext& c, const std::vector<json>& ranked, const fs::path& run_dir) {
  const fs::path results_dir = run_dir / "results";
  fs::remove_all(results_dir);
  fs::create_directories(results_dir);
  json out = json::array();
  for (std::size_t r = 0; r < ranked.size(); ++r) {
    log::info(fmt::format("result {} of {}: {} (score {:.4f})", r + 1, ranked.size(), ranked[r].at("dir").get<std::string>(),
                          ranked[r].at("metrics").at("rank_score").get<double>()));
    out.push_back(write_one(c, ranked[r], int(r), results_dir));
  }
  return out;
}

}  // namespace genzi::pipeline
