// `genzi fit` end to end, in process: the command as registered by apps/genzi/cmd_fit.cpp, on a small scene
// written as OBJ, three cameras and the small synthetic body model. A genzi::Error escaping run() is what
// main() turns into exit code 2.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/types.h>
#include <torch/utils.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "../body/synthetic_model.h"
#include "commands.h"
#include "test_command.h"
#include "genzi/body/body_model.h"
#include "genzi/body/initial_state.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/image.h"
#include "genzi/core/npy.h"
#include "genzi/lift/keypoints.h"
#include "genzi/scene/import.h"
#include "genzi/views/views_json.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::lift {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void run(std::vector<std::string> args) { test::run_command(add_fit_command, "fit", std::move(args)); }

// A 4 x 4 m floor and a 0.4 m stool whose seat (z = 0.45) holds the interaction point.
constexpr const char* kSceneObj = R"(v -2 -2 0
v 2 -2 0
v 2 2 0
v -2 2 0
v -0.2 -0.2 0
v 0.2 -0.2 0
v 0.2 0.2 0
v -0.2 0.2 0
v -0.2 -0.2 0.45
v 0.2 -0.2 0.45
v 0.2 0.2 0.45
v -0.2 0.2 0.45
f 1 2 3
f 1 3 4
f 9 10 11
f 9 11 12
f 5 6 10
f 5 10 9
f 6 7 11
f 6 11 10
f 7 8 12
f 7 12 11
f 8 5 9
f 8 9 12
)";
const Eigen::Vector3d kPoint(0, 0, 0.45);
constexpr int kImageSize = 64;

struct Inputs {
  fs::path dir, scene, views, model, keypoints;
  views::ViewSet set;
};

// Halpe-26 detections of the body in its initial placement (zero pose), shifted by a few pixels so the fit has
// something to do; `score` for every point.
KeypointHypothesis detections(const Inputs& in, int id, double score) {
  const body::BodyModel model = body::BodyModel::load(in.model);
  torch::NoGradGuard no_grad;
  const at::Tensor rest = model.rest_joints().to(torch::kDouble)[0];
  const auto j = rest.accessor<double, 2>();
  Eigen::Vector3d mean_eye = Eigen::Vector3d::Zero();
  for (const views::View& v : in.set.views) mean_eye += v.camera.eye;
  const Eigen::Vector3d t0 = 0.5 * (mean_eye / double(in.set.views.size()) + kPoint);
  const Eigen::Matrix3d r0 = body::placement_rotation(body::kPlacementAxes, body::kSketchfabPlacementAngles);
  const Eigen::Vector3d pelvis(j[0][0], j[0][1], j[0][2]);
  const auto world = [&](int64_t k) { return Eigen::Vector3d(r0 * (Eigen::Vector3d(j[k][0], j[k][1], j[k][2]) - pelvis) + pelvis + t0); };

  KeypointHypothesis h{.id = id, .views = {}};
  for (const views::View& v : in.set.views) {
    ViewKeypoints d{.view = v.id, .keypoints = std::vector<Keypoint2d>(26, Keypoint2d{32, 32, score})};
    const auto place = [&](const body::JointKeypointPair& pair) {
      const Eigen::Vector2d uv = v.camera.project(world(pair.smplx_joint)) + Eigen::Vector2d(1.5, -1.0);
      d.keypoints[std::size_t(pair.halpe_keypoint)] = {uv.x(), uv.y(), score};
    };
    std::for_each(body::kTorsoPairs.begin(), body::kTorsoPairs.end(), place);
    std::for_each(body::kLimbPairs.begin(), body::kLimbPairs.end(), place);
    h.views.push_back(d);
  }
  return h;
}

Inputs make_inputs(const std::string& name) {
  Inputs in;
  in.dir = test::scratch_dir(name);
  in.scene = in.dir / "stool.obj";
  write_file_atomically(in.scene, kSceneObj);
  const scene::Scene scene = scene::load_scene(in.scene, {.unit = "m", .up = "z"});
  in.set.file_to_world = scene.normalization.file_to_world;
  in.set.point_file = in.set.point_world = kPoint;
  for (int k = 0; k < 3; ++k) {
    const double azimuth = 2.0 * M_PI * k / 3.0, elevation = 0.35;
    views::View v;
    v.id = k;
    v.camera.eye = kPoint + 2.5 * Eigen::Vector3d(std::cos(azimuth) * std::cos(elevation),
                                                  std::sin(azimuth) * std::cos(elevation), std::sin(elevation));
    v.camera.look_at = kPoint;
    v.camera.width = v.camera.height = kImageSize;
    in.set.views.push_back(v);
  }
  in.views = in.dir / "views.json";
  views::write_views_json(in.views, in.set);
  in.model = in.dir / "synthetic_NEUTRAL.npz";
  write_npz(in.model, test::synthetic_model_npz({}));
  in.keypoints = in.dir / "kp.json";
  write_keypoints_json(in.keypoints, {.layout = "halpe26", .hypotheses = {detections(in, 0, 0.9), detections(in, 1, 0.1)}});
  return in;
}

std::vector<std::string> base_args(const Inputs& in, const fs::path& out) {
  return {"--scene", in.scene.string(), "--views", in.views.string(), "--keypoints", in.keypoints.string(),
          "--body", in.model.string(), "--out", out.string(), "--unit", "m", "--up", "z",
          "--set", "lift.steps=[5, 5, 5, 5]", "--set", "sdf.voxel_size=0.1", "--set", "sdf.box_size=[2, 2, 2]",
          "--set", "render.samples_per_pixel=1"};
}

json read_json(const fs::path& path) { return json::parse(read_file(path)); }

TEST(FitCommand, FitsEveryHypothesisAndWritesEveryOutput) {
  const Inputs in = make_inputs("fit_command");
  const fs::path out = in.dir / "out";
  run(base_args(in, out));

  const fs::path hyp = out / "hyp_000";
  for (const char* file : {"smplx.npz", "smplx.json", "smplx_blender.npz", "human.obj", "human.ply", "params_state.json",
                           "view_weights.json", "loss_trace.json", "fit.json"}) {
    EXPECT_TRUE(fs::exists(hyp / file)) << file;
  }
  for (const char* overlay : {"overlay_view000.png", "overlay_view001.png", "overlay_view002.png"}) {
    const Image8 image = read_image(hyp / overlay);
    EXPECT_EQ(image.width, kImageSize) << overlay;
  }
  EXPECT_TRUE(fs::exists(out / "config.yaml"));
  const json fit = read_json(hyp / "fit.json");
  EXPECT_EQ(fit["steps_done"], 20);
  EXPECT_EQ(fit["hypothesis"], 0);
  EXPECT_EQ(fit["pose_space"], "axis_angle");  // no --vposer
  EXPECT_EQ(fit["body_model"], in.model.string());
  EXPECT_EQ(read_json(hyp / "loss_trace.json")["entries"].size(), 2u);  // steps 0 and 19
  EXPECT_EQ(read_json(hyp / "view_weights.json")["views"].size(), 3u);
  EXPECT_EQ(read_npz(hyp / "smplx.npz").at("transl").shape, (std::vector<int64_t>{1, 3}));

  const json summary = read_json(out / "fit_summary.json")["hypotheses"];
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[0]["status"], "fitted");
  EXPECT_EQ(summary[0]["views"], json({0, 1, 2}));
  EXPECT_EQ(summary[1]["status"], "skipped");  // every score 0.1 < keypoints.score_thresh
  EXPECT_EQ(summary[1]["dropped_views"], json({0, 1, 2}));
  EXPECT_FALSE(fs::exists(out / "hyp_001" / "fit.json"));

  // Refinement from the first fit's state, one hypothesis straight into its folder, fixed weights, no SDF.
  const fs::path refined = in.dir / "refined";
  std::vector<std::string> args = base_args(in, refined);
  const std::vector<std::string> extra = {"--set", "lift.steps=[1, 1, 1, 1]", "--hypothesis", "0", "--no-sdf", "--fixed-view-weights", "--stage", "1",
                                          "--init", (hyp / "params_state.json").string()};
  args.insert(args.end(), extra.begin(), extra.end());
  run(args);
  EXPECT_EQ(read_json(refined / "fit.json")["stage"], 1);
  EXPECT_EQ(read_json(refined / "fit.json")["steps_done"], 4);
  const json weights = read_json(refined / "view_weights.json");
  EXPECT_EQ(weights["fixed"], true);
  EXPECT_EQ(weights["views"][2]["weight"], 1.0);
  EXPECT_TRUE(fs::exists(refined / "overlay_view001.png"));
  EXPECT_NE(read_file(refined / "config.yaml").find("learn_view_weights: false"), std::string::npos);
}

TEST(FitCommand, BadKeypointsFailNamingTheFile) {
  const Inputs in = make_inputs("fit_command_bad");
  const auto fails = [&](const fs::path& keypoints, std::initializer_list<std::string> parts) {
    std::vector<std::string> args = base_args(in, in.dir / "out");
    args[5] = keypoints.string();
    std::vector<std::string> all(parts);
    all.push_back(keypoints.string());
    const std::string message = test::error_of([&] { run(args); });
    for (const std::string& part : all) EXPECT_NE(message.find(part), std::string::npos) << "'" << message << "' lacks " << part;
  };
  fails(in.dir / "absent.json", {});
  write_file_atomically(in.dir / "broken.json", "{\"layout\": \"halpe26\", \"hypotheses\": [");
  fails(in.dir / "broken.json", {"not valid JSON"});
  write_file_atomically(in.dir / "layout.json", R"({"layout": "openpose", "hypotheses": []})");
  fails(in.dir / "layout.json", {"'layout'", "openpose"});
  KeypointHypothesis stray = detections(in, 0, 0.9);
  stray.views[1].view = 9;
  write_keypoints_json(in.dir / "stray.json", {.layout = "halpe26", .hypotheses = {stray}});
  fails(in.dir / "stray.json", {"view 9"});
  write_keypoints_json(in.dir / "weak.json", {.layout = "halpe26", .hypotheses = {detections(in, 3, 0.1)}});
  fails(in.dir / "weak.json", {"nothing was fitted"});
  EXPECT_EQ(read_json(in.dir / "out" / "fit_summary.json")["hypotheses"][0]["status"], "skipped");
  EXPECT_FALSE(fs::exists(in.dir / "out" / "fit.json"));
}

}  // namespace
}  // namespace genzi::lift
