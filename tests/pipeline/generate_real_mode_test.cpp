// Real mode end to end (genzi generate --sd --pose --clip) on tiny random-weight models made by the oracle
// scripts. Random weights paint noise and the pose model's keypoints are arbitrary, so these tests check the
// plumbing only: every step runs, every output is written, the models are recorded, and the failure paths end
// with the right status. They say nothing about quality.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/builtin_configs.h"
#include "genzi/lift/keypoints.h"
#include "genzi/pipeline/generate.h"
#include "test_errors.h"
#include "test_oracle.h"
#include "test_paths.h"

namespace genzi::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct TinyModels {
  fs::path sd, pose, clip;
};

std::string quoted(const fs::path& path) { return fmt::format("'{}'", path.string()); }

const TinyModels& tiny_models() {
  static const TinyModels models = [] {
    const fs::path dir = test::scratch_dir("pipeline_tiny_models");
    for (const char* part : {"sd", "vitpose", "clip"}) fs::create_directories(dir / part);
    test::run_oracle("sd_inpaint_oracle.py",
                     fmt::format("--out {} --prompt 'a woman' --negative '' --steps 1 --side 4", quoted(dir / "sd")),
                     dir / "sd");
    test::run_pose_oracle("pose2d_models_oracle.py", quoted(dir / "vitpose"), dir / "vitpose");
    test::run_oracle("clip_oracle.py", quoted(dir / "clip"), dir / "clip");
    return TinyModels{dir / "sd" / "pipeline", dir / "vitpose" / "plain", dir / "clip" / "clip"};
  }();
  return models;
}

json read_json(const fs::path& path) { return json::parse(read_file(path)); }

// The armchair of the shipped house (metres, +y up), with everything small enough for tiny models:
// 128² views (the tiny UNet's 8² cross-attention layers are the ones the dynamic mask reads), two denoising steps,
// one hypothesis per stage and a short fit. Small views see less of the point's patch: min_ratio is lowered.
GenerateRequest tiny_real_request(const fs::path& out) {
  GenerateRequest request;
  request.scene = (test::scenes_dir() / "fzk_haus" / "fzk_haus.glb").string();
  request.prompt = "sitting in the armchair";
  request.point_file = Eigen::Vector3d(10.84, 0.42, -2.53);
  request.out_dir = out;
  request.config.merge_yaml(demo_config_yaml, "configs/demo.yaml");
  for (const char* assignment :
       {"views.max_views=3", "views.min_ratio=0.1", "render.image_size=128", "render.samples_per_pixel=1", "sdf.voxel_size=0.05",
        "generate.inpaints_per_view=[1, 1]", "lift.steps=[5, 5, 5, 5]", "imagine.diffusion.steps=2",
        "imagine.diffusion.dynamic_mask_stop=1", "imagine.diffusion.attention_side=8"}) {
    request.config.apply_override(assignment);
  }
  const TinyModels& models = tiny_models();
  request.models.sd_dir = models.sd.string();
  request.models.pose_dir = models.pose.string();
  request.models.clip_dir = models.clip.string();
  return request;
}

TEST(GenerateRealMode, RunsEveryStepOnTinyRandomModels) {
  GenerateRequest request = tiny_real_request(test::scratch_dir("pipeline_real_mode"));
  // Every keypoint counts whatever its score, so the fit, the CLIP ranking and the results all run.
  request.config.apply_override("keypoints.score_thresh=-1e9");
  const GenerateSummary summary = generate(request);
  ASSERT_EQ(summary.status, "complete") << summary.message;
  EXPECT_NE(summary.message.find("ranked by clip"), std::string::npos) << summary.message;

  const json run = read_json(request.out_dir / "run.json");
  EXPECT_EQ(run["mode"], "diffusion");
  EXPECT_EQ(run["source"]["prompt_prefix"], "a woman");
  EXPECT_EQ(run["models"]["sd"]["kind"], "SD inpainting (other)");
  EXPECT_EQ(run["models"]["sd"]["dtype"], "fp32");
  EXPECT_EQ(run["models"]["pose"]["layout"], "coco17");
  EXPECT_EQ(run["models"]["pose"]["fit_targets_without_keypoint"], json::array({"left_foot", "right_foot"}));
  EXPECT_NE(run["models"]["clip"]["kind"].get<std::string>().find("CLIP"), std::string::npos);
  EXPECT_EQ(run["ranking"]["method"], "clip");
  EXPECT_EQ(run["ranking"]["prompt"], "a woman, sitting in the armchair");

  const fs::path hypothesis = request.out_dir / "stage000_hyp000";
  for (const char* file : {"view_000.png", "mask_000.png", "view_000/mask_000.png", "keypoints.json", "fit.json"})
    EXPECT_TRUE(fs::exists(hypothesis / file)) << file;
  const lift::KeypointFile keypoints = lift::read_keypoints_json(hypothesis / "keypoints.json");
  EXPECT_EQ(keypoints.layout, "coco17");
  ASSERT_FALSE(keypoints.hypotheses.empty());
  for (const lift::ViewKeypoints& view : keypoints.hypotheses[0].views) EXPECT_EQ(view.keypoints.size(), 17u);

  const json metrics = read_json(request.out_dir / "results" / "rank_00" / "metrics.json");
  EXPECT_TRUE(metrics.contains("clip_score")) << metrics.dump();
  ASSERT_TRUE(metrics.contains("clip_view_cosines")) << metrics.dump();
  const auto cosines = metrics["clip_view_cosines"].get<std::vector<double>>();
  EXPECT_EQ(cosines.size(), read_json(request.out_dir / "views" / "views.json")["views"].size());
  double sum = 0;
  for (double cosine : cosines) sum += cosine;
  EXPECT_NEAR(metrics["clip_score"].get<double>(), sum / double(cosines.size()), 1e-12);
  // The evaluation's aggregates over the fits of each stage (spec §8.4).
  const json& stage0 = run["clip"]["stage0"];
  ASSERT_GT(stage0["fits"].get<int>(), 0) << run["clip"].dump();
  EXPECT_LE(stage0["mean_of_all"].get<double>(), stage0["mean_of_max"].get<double>());
  EXPECT_EQ(run["clip"]["prompt"], "a woman, sitting in the armchair");
  EXPECT_TRUE(fs::exists(request.out_dir / "report.html"));
  EXPECT_NE(read_file(request.out_dir / "report.html").find("left_foot, right_foot (fitted without those targets)"),
            std::string::npos);
}

TEST(GenerateRealMode, NoAcceptedPersonEndsWithNoResults) {
  GenerateRequest request = tiny_real_request(test::scratch_dir("pipeline_real_mode_nobody"));
  request.config.apply_override("keypoints.score_thresh=1e9");  // no keypoint is ever detected
  const GenerateSummary summary = generate(request);
  EXPECT_EQ(summary.status, "no_results");
  const json run = read_json(request.out_dir / "run.json");
  EXPECT_EQ(run["status"], "no_results");
  ASSERT_FALSE(run["failures"].empty());
  EXPECT_EQ(run["failures"][0]["status"], "skipped");
  EXPECT_FALSE(fs::exists(request.out_dir / "results" / "rank_00"));
  EXPECT_TRUE(fs::exists(request.out_dir / "report.html"));
}

TEST(GenerateRealMode, ModelFlagsAreCheckedBeforeAnyOutput) {
  GenerateRequest request = tiny_real_request(test::scratch_dir("pipeline_real_mode_flags") / "run");
  request.models.pose_dir.clear();
  test::expect_error([&] { generate(request); }, {"--pose"});
  request.models.sd_dir.clear();
  request.models.pose_dir = tiny_models().pose.string();
  test::expect_error([&] { generate(request); }, {"--sd"});
  request.models = tiny_real_request(request.out_dir).models;
  request.models.dtype = "fp16";
  test::expect_error([&] { generate(request); }, {"--dtype", "CUDA"});
  EXPECT_FALSE(fs::exists(request.out_dir / "run.json"));
}

}  // namespace
}  // namespace genzi::pipeline
