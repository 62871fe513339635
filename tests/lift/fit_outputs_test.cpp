#include "genzi/lift/fit_outputs.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/types.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "../body/synthetic_model.h"
#include "genzi/body/export.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/npy.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::lift {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

body::BodyModel small_model() {
  return body::BodyModel(body::model_data_from_npz(test::synthetic_model_npz({}), "synthetic_NEUTRAL.npz"),
                         {.num_pca_comps = 12});
}

FitState some_state() {
  FitState s;
  s.transl = {0.25, -1.5, 0.875};
  s.global_orient_6d = {1, 0, 0, 0.5, 0, 1};
  s.pose_space = body::PoseSpace::vposer;
  for (int i = 0; i < 32; ++i) s.pose.push_back(0.01 * i - 0.1);
  s.betas.assign(10, 0.0);
  s.betas[3] = 1.0 / 3.0;
  return s;
}

// A fit as fit_body returns it, on the small model: the final forward and a trace of two log steps.
BodyFit some_fit(const body::BodyModel& model) {
  BodyFit fit;
  fit.state = some_state();
  at::manual_seed(3);
  fit.params.global_orient = at::randn({1, 3}) * 0.3;
  fit.params.body_pose = at::randn({1, 63}) * 0.2;
  fit.params.betas = at::randn({1, 10}) * 0.5;
  fit.params.transl = torch::tensor({{0.25f, -1.5f, 0.875f}});
  const body::BodyOutput out = model.forward(fit.params);
  fit.vertices = out.vertices[0];
  fit.joints = out.joints[0];
  fit.view_ids = {0, 3, 5};
  fit.view_weights = {0.5, 0.75, 0.125};
  TraceEntry first;
  first.step = 0;
  first.total = 2.5;
  first.value.fill(kNaN);
  first.value[std::size_t(Term::joint2d_torso)] = 1.25;
  first.weight[std::size_t(Term::joint2d_torso)] = 1.0;
  first.view_weights = {0.5, 0.5, 0.5};
  TraceEntry second = first;
  second.step = 49;
  second.total = kNaN;
  second.self_collisions = 4;
  fit.trace = {first, second};
  fit.timings.total_s = 1.5;
  fit.timings.backward_s = 0.25;
  fit.steps_done = 50;
  fit.skipped_steps = 2;
  return fit;
}

json read_json(const fs::path& path) { return json::parse(read_file(path)); }

TEST(FitOutputs, WritesEveryFileAndTheyReadBack) {
  const body::BodyModel model = small_model();
  const BodyFit fit = some_fit(model);
  const fs::path dir = test::scratch_dir("fit_outputs") / "hyp_000";
  write_fit_outputs(dir, model, fit, {.hypothesis = 4, .stage = 1, .body_model = "synthetic", .fixed_view_weights = false});

  const NpzArchive npz = read_npz(dir / "smplx.npz");
  ASSERT_TRUE(npz.count("transl") && npz.count("body_pose") && npz.count("global_orient") && npz.count("betas"));
  EXPECT_EQ(npz.at("transl").shape, (std::vector<int64_t>{1, 3}));
  EXPECT_FLOAT_EQ(float(npz.at("transl").as_double(1)), -1.5f);
  EXPECT_EQ(npz.at("body_pose").shape, (std::vector<int64_t>{1, 63}));
  EXPECT_FLOAT_EQ(float(npz.at("body_pose").as_double(17)), fit.params.body_pose[0][17].item<float>());
  const body::SmplxParams json_params = body::read_params_json(dir / "smplx.json");
  EXPECT_NEAR(json_params.global_orient(0, 2), fit.params.global_orient[0][2].item<float>(), 1e-7);
  const NpzArchive blender = read_npz(dir / "smplx_blender.npz");
  EXPECT_EQ(blender.at("poses").shape, (std::vector<int64_t>{1, 165}));
  EXPECT_EQ(blender.at("trans").shape, (std::vector<int64_t>{1, 3}));

  // The OBJ has one vertex line per vertex, at the fit's positions.
  std::istringstream obj(read_file(dir / "human.obj"));
  int64_t vertex_lines = 0;
  for (std::string line; std::getline(obj, line);) vertex_lines += line.rfind("v ", 0) == 0 ? 1 : 0;
  EXPECT_EQ(vertex_lines, fit.vertices.size(0));
  EXPECT_GT(fs::file_size(dir / "human.ply"), std::uintmax_t(fit.vertices.size(0) * 12));

  const json weights = read_json(dir / "view_weights.json");
  EXPECT_EQ(weights["fixed"], false);
  ASSERT_EQ(weights["views"].size(), 3u);
  EXPECT_EQ(weights["views"][1]["view"], 3);
  EXPECT_EQ(weights["views"][1]["weight"], 0.75);

  const json trace = read_json(dir / "loss_trace.json");
  EXPECT_EQ(trace["views"], json({0, 3, 5}));
  ASSERT_EQ(trace["entries"].size(), 2u);
  const json& e0 = trace["entries"][0];
  EXPECT_EQ(e0["step"], 0);
  EXPECT_EQ(e0["total"], 2.5);
  EXPECT_EQ(e0["terms"].size(), kNumTerms);
  EXPECT_EQ(e0["terms"]["joint2d_torso"]["value"], 1.25);
  EXPECT_EQ(e0["terms"]["joint2d_torso"]["weight"], 1.0);
  EXPECT_TRUE(e0["terms"]["view_count"]["value"].is_null());  // NaN: not evaluated
  EXPECT_EQ(e0["terms"]["view_count"]["weight"], 0.0);
  EXPECT_EQ(e0["view_weights"], json({0.5, 0.5, 0.5}));
  EXPECT_TRUE(trace["entries"][1]["total"].is_null());
  EXPECT_EQ(trace["entries"][1]["step"], 49);
  EXPECT_EQ(trace["entries"][1]["self_collisions"], 4);

  const json info = read_json(dir / "fit.json");
  EXPECT_EQ(info["hypothesis"], 4);
  EXPECT_EQ(info["stage"], 1);
  EXPECT_EQ(info["steps_done"], 50);
  EXPECT_EQ(info["skipped_steps"], 2);
  EXPECT_TRUE(info["failure"].is_null());
  EXPECT_EQ(info["timings"]["total_s"], 1.5);
  EXPECT_EQ(info["timings"]["backward_s"], 0.25);
  EXPECT_EQ(info["pose_space"], "vposer");
  EXPECT_EQ(info["body_model"], "synthetic");

  const FitState back = read_fit_state_json(dir / "params_state.json");
  const FitState& s = fit.state;
  EXPECT_EQ(back.transl, s.transl);
  EXPECT_EQ(back.global_orient_6d, s.global_orient_6d);
  EXPECT_EQ(back.pose_space, s.pose_space);
  EXPECT_EQ(back.pose, s.pose);
  EXPECT_EQ(back.betas, s.betas);  // exact: doubles are printed to round-trip
}

TEST(FitOutputs, FailureIsRecorded) {
  const body::BodyModel model = small_model();
  BodyFit fit = some_fit(model);
  fit.failure = "term angle is nan at step 7";
  const fs::path path = test::scratch_dir("fit_outputs_failure") / "fit.json";
  write_fit_json(path, fit, {});
  EXPECT_EQ(read_json(path)["failure"], "term angle is nan at step 7");
}

TEST(FitOutputs, AxisAngleStateRoundTrips) {
  FitState s = some_state();
  s.pose_space = body::PoseSpace::axis_angle;
  s.pose.assign(63, -0.0625);
  const fs::path path = test::scratch_dir("fit_state_axis_angle") / "params_state.json";
  write_fit_state_json(path, s);
  const FitState back = read_fit_state_json(path);
  EXPECT_EQ(back.pose_space, body::PoseSpace::axis_angle);
  EXPECT_EQ(back.pose, s.pose);
}

TEST(FitOutputs, MalformedStatesNameTheFileAndField) {
  const fs::path dir = test::scratch_dir("fit_state_malformed");
  const fs::path good = dir / "good.json";
  write_fit_state_json(good, some_state());
  const json base = read_json(good);
  const auto expect = [&](const std::string& name, const json& root, std::initializer_list<std::string> parts) {
    const fs::path path = dir / (name + ".json");
    write_file_atomically(path, root.dump());
    const std::string message = test::error_of([&] { read_fit_state_json(path); });
    EXPECT_NE(message.find(path.string()), std::string::npos) << name << ": " << message;
    for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << name << ": " << message << " lacks " << part;
  };
  json missing = base;
  missing.erase("betas");
  expect("missing", missing, {"'betas'", "missing"});
  json short_pose = base;
  short_pose["pose"] = json::array({0.0, 1.0});
  expect("short_pose", short_pose, {"'pose'", "32"});
  json wrong_space = base;
  wrong_space["pose_space"] = "quaternion";
  expect("wrong_space", wrong_space, {"pose_space"});
  json degenerate = base;
  degenerate["global_orient_6d"] = json::array({1, 2, 0, 0, 0, 0});  // columns (1,0,0) and (2,0,0)
  expect("degenerate", degenerate, {"'global_orient_6d'", "degenerate"});
  json text = base;
  text["transl"][1] = "up";
  expect("text", text, {"'transl[1]'"});
  const fs::path inf_path = dir / "inf.json";
  std::string with_inf = base.dump();
  with_inf.replace(with_inf.find("0.875"), 5, "1e999");
  write_file_atomically(inf_path, with_inf);
  test::expect_error([&] { read_fit_state_json(inf_path); }, {inf_path.string(), "not valid JSON", "1e999"});
}

}  // namespace
}  // namespace genzi::lift
