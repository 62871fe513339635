// The lifting benchmark's ground truth: pose signs on the stand-in body, placement of the built-in room cases,
// the corruption proportions, the SMPL-X-sized synthetic model and one clean fit.
#include <gtest/gtest.h>
#include <torch/types.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/body/vertex_joints.h"
#include "genzi/core/config.h"
#include "genzi/core/error.h"
#include "genzi/lift/synthetic_benchmark.h"
#include "genzi/lift/synthetic_cases.h"
#include "genzi/lift/synthetic_observations.h"
#include "genzi/lift/synthetic_poses.h"

namespace genzi::lift {
namespace {

const NpzArchive& standin_archive() {
  static const NpzArchive archive = body::make_standin_model();
  return archive;
}

const body::BodyModel& standin() {
  static const body::BodyModel model(body::model_data_from_npz(standin_archive(), "standin"),
                                     body::BodyModelOptions{.num_pca_comps = 12});
  return model;
}

Eigen::Vector3d joint(const PosedBody& body, int64_t index) { return body.joints.row(index).transpose(); }

// Canonical frame (identity orientation): +y up, facing +z, the body's left on +x.
PosedBody canonical(const std::string& pose) {
  return pose_body(standin(), pose, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
}

TEST(SyntheticPoses, SittingFlexesHipsForwardAndKneesDownWithFeetFlat) {
  const PosedBody body = canonical("sit");
  for (int side = 0; side < 2; ++side) {
    const int hip = 1 + side, knee = 4 + side, ankle = 7 + side;
    EXPECT_GT(joint(body, knee).z() - joint(body, hip).z(), 0.3) << "thigh forward";
    EXPECT_NEAR(joint(body, knee).y(), joint(body, hip).y(), 0.05) << "thigh horizontal";
    EXPECT_LT(joint(body, ankle).y() - joint(body, knee).y(), -0.3) << "shin down";
    EXPECT_NEAR(joint(body, ankle).z(), joint(body, knee).z(), 0.05) << "shin vertical";
    // Big toe (55 + 5 / 8) and heel (55 + 7 / 10) at one height: the foot is flat.
    const int64_t toe = body::kFirstVertexJoint + 5 + 3 * side, heel = body::kFirstVertexJoint + 7 + 3 * side;
    EXPECT_NEAR(joint(body, toe).y(), joint(body, heel).y(), 0.03);
  }
  // Hands forward of the hips, below the shoulders.
  EXPECT_GT(joint(body, 20).z(), joint(body, 1).z() + 0.15);
  EXPECT_LT(joint(body, 20).y(), joint(body, 16).y() - 0.2);
}

TEST(SyntheticPoses, StandingArmsHangDownAtTheSides) {
  const PosedBody body = canonical("stand");
  EXPECT_LT(joint(body, 20).y(), joint(body, 16).y() - 0.4);  // left wrist below the left shoulder
  EXPECT_LT(joint(body, 21).y(), joint(body, 17).y() - 0.4);
  EXPECT_GT(joint(body, 20).x(), 0.1);  // the left hand stays on the left
  EXPECT_LT(joint(body, 21).x(), -0.1);
  EXPECT_NEAR(joint(body, 7).y(), joint(body, 8).y(), 0.01);
}

TEST(SyntheticPoses, StairsPoseLiftsTheLeftFootOneStepUpAndForward) {
  const PosedBody body = canonical("stand_stairs");
  const Eigen::Vector3d step = joint(body, 7) - joint(body, 8);
  EXPECT_NEAR(step.y(), 0.17, 0.03);
  EXPECT_NEAR(step.z(), 0.32, 0.04);
  const int64_t toe = body::kFirstVertexJoint + 5, heel = body::kFirstVertexJoint + 7;
  EXPECT_NEAR(joint(body, toe).y(), joint(body, heel).y(), 0.03) << "the raised foot stays flat";
}

TEST(SyntheticPoses, HighStepPoseLiftsTheLeftFootHigherAndFurther) {
  const PosedBody body = canonical("stand_high_step");
  const Eigen::Vector3d step = joint(body, 7) - joint(body, 8);
  EXPECT_NEAR(step.y(), 0.37, 0.04);
  EXPECT_NEAR(step.z(), 0.50, 0.06);
  const int64_t toe = body::kFirstVertexJoint + 5, heel = body::kFirstVertexJoint + 7;
  EXPECT_NEAR(joint(body, toe).y(), joint(body, heel).y(), 0.03);
}

TEST(SyntheticPoses, AnchorOrientationTurnsUpAndFacing) {
  const Eigen::Vector3d facing(1, 1, 0.3);
  const Eigen::Matrix3d upright = anchor_orientation(PoseAnchor::seat, facing);
  EXPECT_NEAR(upright.determinant(), 1.0, 1e-12);
  EXPECT_TRUE((upright * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
  EXPECT_TRUE((upright * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(1, 1, 0).normalized()));
  const Eigen::Matrix3d lying = anchor_orientation(PoseAnchor::back, Eigen::Vector3d(-1, 0, 0));
  EXPECT_TRUE((lying * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ()));  // chest up
  EXPECT_TRUE((lying * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX()));  // head towards -x
  EXPECT_THROW(anchor_orientation(PoseAnchor::feet, Eigen::Vector3d::UnitZ()), Error);
  EXPECT_THROW(synthetic_pose("cartwheel"), Error);
}

TEST(SyntheticCases, BuiltInRoomGroundTruthIsContactCorrectAndPenetrationFree) {
  const Config config = Config::defaults();
  for (const SyntheticCaseSpec& spec : select_case_specs({"room_"})) {
    SCOPED_TRACE(spec.name);
    const SyntheticCase c = build_case(spec, standin(), config, "");
    const eval::PhysicalMetrics m = eval::physical_metrics(c.sdf, c.truth.body.vertices);
    EXPECT_GE(m.non_collision, 0.99);
    EXPECT_EQ(m.contact, 1.0);
    EXPECT_NEAR(m.min_psi, -kPlacementContactDepth, 0.0002);
    EXPECT_GE(c.views.size(), 3u);
    EXPECT_LE(c.views.size(), 16u);
  }
}

TEST(SyntheticCases, FiltersSelectByNameAndRejectUnknownNames) {
  EXPECT_EQ(select_case_specs({}).size(), synthetic_case_specs().size());
  EXPECT_EQ(select_case_specs({"room_bed"}).size(), 1u);
  EXPECT_THROW(select_case_specs({"no_such_case"}), Error);
}

std::vector<geometry::Camera> ring_of_cameras(int count) {
  std::vector<geometry::Camera> cameras;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * std::numbers::pi * i / count;
    geometry::Camera camera;
    camera.eye = {2 * std::cos(a), 2 * std::sin(a), 1.0};
    camera.look_at = {0, 0, 1.0};
    cameras.push_back(camera);
  }
  return cameras;
}

FitJoints standing_joints(double shift) {
  const PosedBody body =
      pose_body(standin(), "stand", anchor_orientation(PoseAnchor::feet, Eigen::Vector3d::UnitX()), {shift, 0, 1.2});
  return body.fit_joints;
}

// A case's draw must not depend on which other cases were selected: `--cases fzk_armchair` reproduces the
// armchair row of a full run.
TEST(SyntheticBenchmark, CorruptionSeedFollowsTheCaseTableNotTheSelection) {
  const std::vector<SyntheticCaseSpec>& table = synthetic_case_specs();
  const std::vector<SyntheticCaseSpec> alone = select_case_specs({"fzk_armchair"});
  ASSERT_EQ(alone.size(), 1u);
  const auto place = std::find_if(table.begin(), table.end(), [&](const auto& s) { return s.name == alone[0].name; });
  ASSERT_GT(place - table.begin(), 0) << "the test needs a case that is not first in the table";
  EXPECT_EQ(case_corruption_seed(1, alone[0], 0), 1u + 1000u * std::uint64_t(place - table.begin()));
  EXPECT_EQ(case_corruption_seed(1, alone[0], 0), case_corruption_seed(1, *place, 0));
  EXPECT_EQ(case_corruption_seed(1, table.front(), 0), 1u);
  EXPECT_NE(case_corruption_seed(1, alone[0], 1), case_corruption_seed(1, alone[0], 0));
  SyntheticCaseSpec unknown = table.front();
  unknown.name = "no_such_case";
  EXPECT_THROW(case_corruption_seed(1, unknown, 0), Error);
}

// Two hand-made fits: the means, the ratio, the minimum non-collision and the contact share, and each target's
// verdict on its own side of its threshold.
TEST(SyntheticBenchmark, SummaryPoolsTheFitsAndJudgesEachTarget) {
  auto score = [](double mpjpe, double pa, double non_collision, double contact) {
    FitScore s;
    s.mpjpe_mm = mpjpe;
    s.pa_mpjpe_mm = pa;
    s.non_collision = non_collision;
    s.contact = contact;
    return s;
  };
  CaseResult a, b;
  a.learned = score(20, 10, 0.99, 1);
  b.learned = score(40, 30, 0.975, 0);
  a.fixed = score(50, 0, 1, 1);
  b.fixed = score(40, 0, 1, 1);
  a.outlier_auc = 1.0;
  b.outlier_auc = 0.8;
  const BenchmarkSummary s = summarise_cases({a, b});
  EXPECT_DOUBLE_EQ(s.mean_mpjpe_mm, 30);
  EXPECT_DOUBLE_EQ(s.mean_pa_mpjpe_mm, 20);
  ASSERT_TRUE(s.ablation_ratio.has_value());
  EXPECT_DOUBLE_EQ(*s.ablation_ratio, 1.5);
  EXPECT_TRUE(s.ablation_met);
  EXPECT_DOUBLE_EQ(*s.mean_outlier_auc, 0.9);
  EXPECT_TRUE(s.mpjpe_met);
  EXPECT_DOUBLE_EQ(s.min_non_collision, 0.975);
  EXPECT_DOUBLE_EQ(s.mean_non_collision, 0.9825);
  EXPECT_TRUE(s.non_collision_met) << "spec 8.3's pooled mean decides, not the smallest fit";
  b.learned.non_collision = 0.96;
  EXPECT_FALSE(summarise_cases({a, b}).non_collision_met) << "a mean of 0.975";
  EXPECT_DOUBLE_EQ(s.mean_contact, 0.5);

  b.fixed.reset();
  const BenchmarkSummary partial = summarise_cases({a, b});
  EXPECT_FALSE(partial.ablation_ratio.has_value()) << "a ratio needs every fit's ablation";
  EXPECT_FALSE(partial.ablation_met);
}

TEST(SyntheticObservations, CorruptsTheStatedProportionsReproducibly) {
  const auto cameras = ring_of_cameras(16);
  const FitJoints truth = standing_joints(0), decoy = standing_joints(0.3);
  CorruptionOptions options;
  options.seed = 7;
  const SyntheticObservations a = synthesize_observations(cameras, truth, decoy, options);
  const SyntheticObservations b = synthesize_observations(cameras, truth, decoy, options);
  ASSERT_EQ(a.targets.size(), 16u);
  EXPECT_EQ(a.outlier_views.size(), 5u);  // round(0.3 * 16)
  EXPECT_EQ(a.dropped_keypoints, 27);     // round(0.1 * 16 * 17)
  std::set<OutlierKind> kinds;
  for (int v : a.outlier_views) kinds.insert(a.outlier_kind[std::size_t(v)]);
  EXPECT_EQ(kinds.size(), 3u);

  int low = 0;
  std::vector<double> residuals;
  for (std::size_t v = 0; v < a.targets.size(); ++v) {
    for (int i = 0; i < kNumFitTargets; ++i) {
      const double score = a.targets[v].score[std::size_t(i)];
      EXPECT_EQ(score, b.targets[v].score[std::size_t(i)]);
      if (score < 0.2) {
        ++low;
        continue;
      }
      EXPECT_GE(score, options.score_min);  // outlier views keep full confidence too
      if (a.outlier_kind[v] != OutlierKind::none) continue;
      const Eigen::Vector2d exact = cameras[v].project(truth[std::size_t(i)]) / 512.0;
      const Eigen::Vector2d d = a.targets[v].xy[std::size_t(i)] - exact;
      residuals.insert(residuals.end(), {d.x(), d.y()});
    }
  }
  EXPECT_EQ(low, 27);
  double sum2 = 0;
  for (double r : residuals) sum2 += r * r;
  EXPECT_NEAR(std::sqrt(sum2 / double(residuals.size())), 0.02, 0.004);

  options.seed = 8;
  const SyntheticObservations c = synthesize_observations(cameras, truth, decoy, options);
  EXPECT_NE(c.targets[0].xy[0], a.targets[0].xy[0]);
}

TEST(SyntheticObservations, CleanOptionsGiveExactProjectionsAndSwapMirrorsSides) {
  const auto cameras = ring_of_cameras(4);
  const FitJoints truth = standing_joints(0);
  const SyntheticObservations clean = synthesize_observations(cameras, truth, truth, CorruptionOptions::clean());
  EXPECT_TRUE(clean.outlier_views.empty());
  EXPECT_EQ(clean.dropped_keypoints, 0);
  EXPECT_TRUE(clean.targets[2].xy[5].isApprox(cameras[2].project(truth[5]) / 512.0));

  const auto twin = left_right_swap();
  const auto joints = fit_target_joints();
  for (int i = 0; i < kNumFitTargets; ++i) {
    EXPECT_EQ(twin[std::size_t(twin[std::size_t(i)])], i);
    const int64_t j = joints[std::size_t(i)], t = joints[std::size_t(twin[std::size_t(i)])];
    if (j == 1) {
      EXPECT_EQ(t, 2);  // left_hip - right_hip
    }
    if (j == 20) {
      EXPECT_EQ(t, 21);  // wrists
    }
    if (j == 0 || j == 12 || j == 15) {
      EXPECT_EQ(t, j);  // the middle joints stay
    }
  }
  CorruptionOptions bad;
  bad.outlier_view_fraction = 1.5;
  EXPECT_THROW(synthesize_observations(cameras, truth, truth, bad), Error);
}

// A clean case (exact projections, full confidence, no outliers) with a shortened schedule must land close.
// The reference's whole schedule on exact keypoints, without the two terms that pull away from the truth by
// design: the no-contact term sinks the closest vertex to the -1 cm margin (the truth touches the seat, 0.5 mm deep),
// and without VPoser the axis-angle L2 prior pulls the hips and knees towards the rest pose. With them the same
// fit ends at about 23 mm (bench/README.md). This is the suite's one slow test (about 30 s on two idle cores).
TEST(SyntheticBenchmark, CleanRoomCaseFitsWithinFifteenMillimetres) {
  Config config = Config::defaults();
  config.apply_override("lift.weights.stage0.scene_nocontact=[0, 0, 0, 0, 0]");
  config.apply_override("lift.weights.stage0.pose_prior=[0, 0, 0, 0, 0]");
  const SyntheticCase c = build_case(select_case_specs({"room_bench_sit"}).front(), standin(), config, "");
  std::vector<geometry::Camera> cameras;
  for (const views::View& view : c.views) cameras.push_back(view.camera);
  const SyntheticObservations clean =
      synthesize_observations(cameras, c.truth.body.fit_joints, c.decoy_joints, CorruptionOptions::clean());
  const FitScore score = fit_and_score(c, clean, standin(), config, true);
  EXPECT_FALSE(score.failure.has_value());
  EXPECT_LE(score.mpjpe_mm, 15.0) << "PA-MPJPE " << score.pa_mpjpe_mm << " mm, pelvis " << score.pelvis_mm << " mm";
}

}  // namespace
}  // namespace genzi::lift
