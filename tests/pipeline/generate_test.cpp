// genzi generate end to end in template mode: plausible geometry on a shipped third-party scene, every output loadable,
// resume after an interruption, refusal of a changed config.
#include "genzi/pipeline/generate.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/builtin_configs.h"
#include "genzi/core/npy.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/import.h"
#include "test_blender.h"
#include "test_browser.h"
#include "test_errors.h"
#include "test_gltf_validator.h"
#include "test_paths.h"

namespace genzi::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The demo's lighter settings, lighter still: the tests check geometry, not the reference's budget.
Config light_config() {
  Config config = Config::defaults();
  config.merge_yaml(demo_config_yaml, "configs/demo.yaml");
  config.set("views.max_views", "4");
  // The demo's 3 cm voxels blur the armchair's armrests into the seat; the reference's 2 cm keep them apart.
  config.set("sdf.voxel_size", "0.02");
  return config;
}

// For the house's furniture: the fit from the reference's start needs more of the schedule than the demo gives it.
Config scene_config() {
  Config config = light_config();
  config.set("views.max_views", "6");
  config.set("lift.steps", "[150, 150, 150, 200]");
  return config;
}

json read_json(const fs::path& path) { return json::parse(read_file(path)); }

fs::path house() { return test::scenes_dir() / "fzk_haus" / "fzk_haus.glb"; }

// Every file a result promises, present and loadable.
void expect_loadable_result(const fs::path& result) {
  for (const char* file : {"smplx.npz", "smplx.json", "smplx_blender.npz", "human.obj", "human.ply",
                           "scene_with_human.glb", "metrics.json", "params_state.json", "render_000.png"}) {
    EXPECT_TRUE(fs::exists(result / file)) << result / file;
  }
  const NpzArchive npz = read_npz(result / "smplx.npz");
  EXPECT_TRUE(npz.count("betas") && npz.count("body_pose") && npz.count("transl"));
  const scene::Scene glb = scene::load_scene(result / "scene_with_human.glb", {.unit = "m", .up = "y"});
  EXPECT_GT(glb.mesh.num_faces(), 0u);
  // A real scene and a whole body mesh: what tests/export/scene_glb_test.cpp validates on small stand-ins.
  test::expect_valid_gltf(result / "scene_with_human.glb", result.parent_path().parent_path());
}

struct SceneCase {
  const char* prompt;
  Eigen::Vector3d point_file;  // fzk_haus: metres, +y up
  const char* expected_template;
};

void expect_plausible(const SceneCase& c, const std::string& name) {
  GenerateRequest request;
  request.scene = house().string();
  request.prompt = c.prompt;
  request.point_file = c.point_file;
  request.out_dir = test::scratch_dir(name);
  request.config = scene_config();
  const GenerateSummary summary = generate(request);
  ASSERT_EQ(summary.status, "complete") << summary.message;
  ASSERT_GE(summary.results, 1);

  const json run = read_json(request.out_dir / "run.json");
  EXPECT_EQ(run["status"], "complete");
  EXPECT_EQ(run["mode"], "template");
  EXPECT_EQ(run["source"]["template"], c.expected_template);
  EXPECT_NE(run["source"]["note"].get<std::string>().find("no image model"), std::string::npos);
  EXPECT_TRUE(fs::exists(request.out_dir / "report.html"));
  EXPECT_TRUE(fs::exists(request.out_dir / "config.yaml"));
  EXPECT_TRUE(fs::exists(request.out_dir / "views" / "views.json"));

  // The run's own report, in a real browser: it loads, and every image it shows (views, hypotheses, overlays,
  // result renders) is there.
  const std::string chromium = test::find_chromium();
  if (chromium.empty()) {
    ADD_FAILURE() << "chromium is not installed (scripts/install-deps.sh installs it)";
  } else {
    const std::string dom = test::run_chromium(chromium, request.out_dir / "report.html", request.out_dir);
    EXPECT_NE(dom.find("data-images=\"ok\""), std::string::npos) << dom.substr(0, 400);
    EXPECT_EQ(dom.find("data-errors"), std::string::npos);
    EXPECT_NE(dom.find("results/rank_00/render_000.png"), std::string::npos);
  }

  const fs::path best = request.out_dir / "results" / "rank_00";
  expect_loadable_result(best);
  test::expect_blender_opens(best, request.out_dir);
  const json metrics = read_json(best / "metrics.json");
  EXPECT_GE(metrics["non_collision"].get<double>(), 0.97) << metrics.dump();
  EXPECT_LE(metrics["min_psi"].get<double>(), 0.02) << "no vertex within 2 cm of the furniture: " << metrics.dump();
  // SMPL-X's pelvis joint sits about 12 cm above the surface a person sits or lies on.
  const double surface_z = c.point_file.y();
  EXPECT_NEAR(metrics["pelvis_world"][2].get<double>(), surface_z + 0.12, 0.15) << metrics.dump();
}

TEST(Generate, SitsInTheArmchairOfTheHouse) {
  expect_plausible({"sit in the armchair", {10.84, 0.42, -2.53}, "sit_chair"}, "generate_armchair");
}

TEST(Generate, LiesOnTheDoubleBedOfTheHouse) {
  expect_plausible({"lie on the double bed", {8.67, 0.50, -7.67}, "lie_back"}, "generate_bed");
}

Eigen::Vector3d room_anchor(const std::string& name) {
  for (const scene::RoomAnchor& a : scene::builtin_room_anchors())
    if (a.name == name) return a.point;
  return Eigen::Vector3d::Zero();
}

GenerateRequest quick_room_request(const fs::path& out, const std::string& prompt, const std::string& anchor = "bench_seat") {
  GenerateRequest request;
  request.scene = kBuiltinRoom;
  request.prompt = prompt;
  request.point_file = room_anchor(anchor);
  request.out_dir = out;
  request.config = light_config();
  request.config.set("lift.steps", "[10, 10, 10, 10]");
  return request;
}

TEST(Generate, ResumesAnInterruptedRunAndRefusesAChangedConfig) {
  const fs::path out = test::scratch_dir("generate_resume");
  GenerateRequest request = quick_room_request(out, "sitting on the bench");
  ASSERT_EQ(generate(request).status, "complete");
  const auto fitted_at = fs::last_write_time(out / "stage000_hyp000" / "fit.json");

  // Killed while writing the results: the step is "running", the folder half there.
  json run = read_json(out / "run.json");
  run["steps"]["results"] = {{"status", "running"}};
  run["status"] = "running";
  write_file_atomically(out / "run.json", run.dump());
  fs::remove_all(out / "results" / "rank_00");

  ASSERT_EQ(generate(request).status, "complete");
  EXPECT_TRUE(fs::exists(out / "results" / "rank_00" / "scene_with_human.glb"));
  EXPECT_EQ(fs::last_write_time(out / "stage000_hyp000" / "fit.json"), fitted_at) << "a complete fit was redone";
  EXPECT_EQ(read_json(out / "run.json")["status"], "complete");

  GenerateRequest changed = request;
  changed.config.set("seed", "2");
  test::expect_error([&] { generate(changed); }, {"another run", "config", "--force"});
  changed.force = true;
  EXPECT_EQ(generate(changed).status, "complete");
  EXPECT_EQ(read_json(out / "run.json")["seed"], 2);
}

TEST(Generate, SameSeedSameResult) {
  const GenerateRequest a = quick_room_request(test::scratch_dir("generate_seed_a"), "sitting on the bench");
  const GenerateRequest b = quick_room_request(test::scratch_dir("generate_seed_b"), "sitting on the bench");
  generate(a);
  generate(b);
  EXPECT_EQ(read_file(a.out_dir / "results" / "rank_00" / "params_state.json"),
            read_file(b.out_dir / "results" / "rank_00" / "params_state.json"));
}

TEST(Generate, AnUnknownVerbFallsBackToStandingAndSaysSo) {
  const GenerateRequest request = quick_room_request(test::scratch_dir("generate_fallback"), "juggling on the bench");
  const GenerateSummary summary = generate(request);
  const json run = read_json(request.out_dir / "run.json");
  EXPECT_TRUE(run["source"]["fallback"].get<bool>());
  EXPECT_EQ(run["source"]["template"], "stand");
  EXPECT_FALSE(summary.report.empty());
}

}  // namespace
}  // namespace genzi::pipeline
