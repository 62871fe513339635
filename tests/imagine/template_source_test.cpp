// Template mode's hypothesis source on the built-in room: what each view of a hypothesis holds, the keypoint
// corruption, determinism, stage 1's prior, the Halpe-26 round trip and the config it reads.
#include "genzi/imagine/template_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "genzi/body/body_model.h"
#include "genzi/body/keypoint_tables.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/config.h"
#include "genzi/core/error.h"
#include "genzi/lift/placement.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"
#include "genzi/views/options.h"
#include "genzi/views/select.h"

namespace genzi::imagine {
namespace {

const body::BodyModel& standin() {
  static const body::BodyModel model(body::model_data_from_npz(body::make_standin_model(), "stand-in"), {});
  return model;
}

constexpr int kImageSize = 128;

Config small_config() {
  Config config = Config::defaults();
  config.set("views.max_views", "4");
  return config;
}

// The bench seat of the built-in room, a small SDF around it and up to 4 views. The views are selected at the
// config's image size (the visibility ratio needs its resolution) and then made 128 px for speed.
struct BenchSite {
  scene::Scene scene = scene::make_builtin_room();
  scene::RayIndex index{scene.mesh};
  Eigen::Vector3d point;
  Eigen::Vector3d facing;
  scene::SdfGrid sdf;
  views::ViewSet views;

  BenchSite() {
    for (const scene::RoomAnchor& a : scene::builtin_room_anchors())
      if (a.name == "bench_seat") point = a.point, facing = a.facing;
    sdf = scene::build_sdf(index, point, {3.0, 3.0, 2.2}, 0.03);
    views = views::select_views(scene, index, point, views::ViewOptions::from_config(small_config()));
    for (views::View& view : views.views) view.camera.width = view.camera.height = kImageSize;
  }

  ImagineRequest request(int stage, int count, std::uint64_t seed) const {
    ImagineRequest r;
    r.scene = &scene;
    r.index = &index;
    r.sdf = &sdf;
    r.views = &views;
    r.prompt = "sit on the bench";
    r.stage = stage;
    r.count = count;
    r.seed = seed;
    return r;
  }
};

const BenchSite& bench() {
  static const BenchSite site;
  return site;
}

TemplateOptions options_with(double noise, double dropout, double outliers) {
  TemplateOptions options = TemplateOptions::from_config(small_config());
  options.corruption.noise_sigma = noise;
  options.corruption.dropout_fraction = dropout;
  options.corruption.outlier_view_fraction = outliers;
  options.direction_hint = bench().facing;
  return options;
}

std::vector<Hypothesis> imagine_bench(const TemplateOptions& options, int stage, int count, std::uint64_t seed) {
  TemplateSource source(standin(), "sit on the bench", options);
  return source.imagine(bench().request(stage, count, seed));
}

// Stage 0, two hypotheses, the config's corruption: made once, several tests read it.
const std::vector<Hypothesis>& stage0() {
  static const std::vector<Hypothesis> hypotheses = imagine_bench(options_with(0.01, 0.05, 0.25), 0, 2, 1);
  return hypotheses;
}

const std::vector<lift::Placement>& bench_placements() {
  static const std::vector<lift::Placement> placements =
      lift::choose_placements(standin(), "sit", bench().sdf, bench().point, bench().facing, 0, "test");
  return placements;
}

// The placement stage-0 hypothesis k uses: the k-th of those turned at most 90 degrees from the hint.
std::size_t stage0_placement(int k) {
  std::vector<std::size_t> facing;
  for (std::size_t i = 0; i < bench_placements().size(); ++i)
    if (std::abs(bench_placements()[i].yaw_from_hint_deg) <= 90.0) facing.push_back(i);
  return facing.at(std::size_t(k) % facing.size());
}

bool same_keypoints(const Hypothesis& a, const Hypothesis& b) {
  for (std::size_t v = 0; v < a.views.size(); ++v)
    for (std::size_t i = 0; i < a.views[v].keypoints->keypoints.size(); ++i) {
      const lift::Keypoint2d &p = a.views[v].keypoints->keypoints[i], &q = b.views[v].keypoints->keypoints[i];
      if (p.x != q.x || p.y != q.y || p.score != q.score) return false;
    }
  return true;
}

TEST(TemplateSource, Halpe26KeypointsGiveBackTheFittingTargets) {
  lift::ViewTargets targets;
  targets.view = 5;
  for (int i = 0; i < lift::kNumFitTargets; ++i) {
    targets.xy[std::size_t(i)] = {0.1 + 0.04 * i, 0.9 - 0.03 * i};
    targets.score[std::size_t(i)] = 0.5 + 0.02 * i;
  }
  const lift::ViewKeypoints halpe = halpe26_from_targets(targets, kImageSize);
  ASSERT_EQ(halpe.keypoints.size(), 26u);
  EXPECT_EQ(halpe.view, 5);
  const lift::ViewTargets back = lift::fit_targets(body::keypoint_layout("halpe26"), halpe, kImageSize);
  for (int i = 0; i < lift::kNumFitTargets; ++i) {
    EXPECT_NEAR(back.xy[std::size_t(i)].x(), targets.xy[std::size_t(i)].x(), 1e-12) << i;
    EXPECT_NEAR(back.xy[std::size_t(i)].y(), targets.xy[std::size_t(i)].y(), 1e-12) << i;
    EXPECT_EQ(back.score[std::size_t(i)], targets.score[std::size_t(i)]) << i;
  }
  // Eyes, ears, small toes and heels are not detected; Head continues the neck-to-nose line past the nose.
  for (int i : {1, 2, 3, 4, 22, 23, 24, 25}) EXPECT_EQ(halpe.keypoints[std::size_t(i)].score, 0.0) << i;
  const lift::Keypoint2d &head = halpe.keypoints[17], &neck = halpe.keypoints[18], &nose = halpe.keypoints[0];
  EXPECT_EQ(head.score, std::min(neck.score, nose.score));
  EXPECT_GT(std::hypot(head.x - neck.x, head.y - neck.y), std::hypot(nose.x - neck.x, nose.y - neck.y));
  EXPECT_THROW(halpe26_from_targets(targets, 0), Error);
}

TEST(TemplateSource, StageZeroMakesImagesMasksAndKeypointsForEveryView) {
  const std::vector<Hypothesis>& hypotheses = stage0();
  const std::vector<views::View>& views = bench().views.views;
  ASSERT_GE(views.size(), 2u);
  ASSERT_LE(views.size(), 4u);
  ASSERT_EQ(hypotheses.size(), 2u);
  ASSERT_GE(bench_placements().size(), 2u);
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    const Hypothesis& h = hypotheses[std::size_t(k)];
    EXPECT_EQ(h.index, k);
    EXPECT_NE(h.note.find("sit_bench"), std::string::npos) << h.note;
    ASSERT_EQ(h.views.size(), views.size());
    const lift::Placement& placement = bench_placements()[stage0_placement(k)];
    for (std::size_t v = 0; v < views.size(); ++v) {
      const ViewHypothesis& view = h.views[v];
      const geometry::Camera& camera = views[v].camera;
      EXPECT_EQ(view.view, views[v].id);
      EXPECT_EQ(view.image.channels, 3);
      EXPECT_EQ(camera.width, kImageSize);
      EXPECT_EQ(view.image.width, camera.width);
      EXPECT_EQ(view.image.height, camera.height);
      ASSERT_EQ(view.mask.channels, 1);
      ASSERT_EQ(view.mask.width, camera.width);
      ASSERT_EQ(view.mask.height, camera.height);
      // The silhouette covers the projected pelvis of hypothesis k's placement.
      const Eigen::Vector2d pelvis = camera.project(placement.body.joints.row(0).transpose());
      int covered = 0;
      for (int dy = -3; dy <= 3; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
          const int x = int(pelvis.x()) + dx, y = int(pelvis.y()) + dy;
          if (x >= 0 && y >= 0 && x < camera.width && y < camera.height) covered += view.mask.at(x, y) != 0;
        }
      EXPECT_GT(covered, 0) << "view " << view.view;
      ASSERT_TRUE(view.keypoints.has_value());
      EXPECT_EQ(view.keypoints->keypoints.size(), 26u);
      EXPECT_EQ(view.keypoints->view, view.view);
    }
  }
  // The best placement faces the hint; a second hypothesis takes the next one facing the cameras, if any.
  EXPECT_EQ(stage0_placement(0), 0u);
  if (stage0_placement(1) == stage0_placement(0)) {
    EXPECT_EQ(hypotheses[0].views[0].image.data, hypotheses[1].views[0].image.data) << "one placement";
  } else {
    EXPECT_NE(hypotheses[0].views[0].image.data, hypotheses[1].views[0].image.data) << "two placements";
  }
}

TEST(TemplateSource, OutlierViewsAreTheOnlyOnesOffTheProjection) {
  const std::vector<views::View>& views = bench().views.views;
  const std::vector<Hypothesis> clean = imagine_bench(options_with(0, 0, 0), 0, 1, 7);
  const std::vector<Hypothesis> outliers = imagine_bench(options_with(0, 0, 0.25), 0, 1, 7);
  const body::KeypointLayout& halpe = body::keypoint_layout("halpe26");
  const lift::Placement& placement = bench_placements().front();
  int off = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const double size = views[v].camera.width;
    const lift::ViewTargets exact = lift::fit_targets(halpe, *clean[0].views[v].keypoints, size);
    const lift::ViewTargets seen = lift::fit_targets(halpe, *outliers[0].views[v].keypoints, size);
    double farthest = 0;
    for (int i = 0; i < lift::kNumFitTargets; ++i) {
      const Eigen::Vector2d projected = views[v].camera.project(placement.body.fit_joints[std::size_t(i)]) / size;
      EXPECT_LT((exact.xy[std::size_t(i)] - projected).norm(), 1e-9) << "no corruption: the exact projection";
      farthest = std::max(farthest, (seen.xy[std::size_t(i)] - exact.xy[std::size_t(i)]).norm() * size);
    }
    off += farthest > 0.5;
  }
  EXPECT_EQ(off, int(std::lround(0.25 * double(views.size()))));
  EXPECT_GE(off, 1);
  EXPECT_NE(outliers[0].note.find("inconsistent views"), std::string::npos) << outliers[0].note;
}

TEST(TemplateSource, TheSameSeedGivesTheSameHypothesesAndAnotherSeedOthers) {
  const std::vector<Hypothesis> again = imagine_bench(options_with(0.01, 0.05, 0.25), 0, 2, 1);
  const std::vector<Hypothesis> other = imagine_bench(options_with(0.01, 0.05, 0.25), 0, 2, 2);
  ASSERT_EQ(again.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(same_keypoints(again[k], stage0()[k])) << k;
    EXPECT_EQ(again[k].note, stage0()[k].note);
    for (std::size_t v = 0; v < again[k].views.size(); ++v) {
      EXPECT_EQ(again[k].views[v].image.data, stage0()[k].views[v].image.data);
      EXPECT_EQ(again[k].views[v].mask.data, stage0()[k].views[v].mask.data);
    }
    EXPECT_FALSE(same_keypoints(other[k], stage0()[k])) << k;
  }
  EXPECT_FALSE(same_keypoints(stage0()[0], stage0()[1])) << "each hypothesis draws its own corruption";
}

TEST(TemplateSource, StageOneKeepsThePlacementNearestThePriorAndDropsKeypointsOutsideItsMask) {
  const std::vector<views::View>& views = bench().views.views;
  // The prior: stage 0's second placement, its masks the left half of every view.
  std::vector<Image8> masks;
  for (const views::View& view : views) {
    Image8 mask(view.camera.width, view.camera.height, 1, 0);
    for (int y = 0; y < mask.height; ++y)
      for (int x = 0; x < mask.width / 2; ++x) mask.at(x, y) = 255;
    masks.push_back(mask);
  }
  const std::vector<Eigen::Vector3f> prior = bench_placements()[1].body.vertices;
  ImagineRequest request = bench().request(1, 2, 1);
  request.prior_masks = &masks;
  request.prior_vertices = &prior;
  request.prior_index = 1;
  TemplateSource source(standin(), "sit on the bench", options_with(0.01, 0.05, 0.25));
  const std::vector<Hypothesis> hypotheses = source.imagine(request);
  ASSERT_EQ(hypotheses.size(), 2u);
  int kept = 0, lost = 0;
  for (const Hypothesis& h : hypotheses) {
    ASSERT_EQ(h.views.size(), views.size());
    EXPECT_NE(h.note.find("nearest the prior"), std::string::npos) << h.note;
    for (std::size_t v = 0; v < views.size(); ++v) {
      EXPECT_EQ(h.views[v].mask.data, masks[v].data);
      EXPECT_NE(h.note.find("placement 2 of"), std::string::npos) << "the prior's placement: " << h.note;
      for (const lift::Keypoint2d& k : h.views[v].keypoints->keypoints) {
        const bool in_image = k.x >= 0 && k.y >= 0 && k.x < views[v].camera.width && k.y < views[v].camera.height;
        if (!in_image) continue;  // beyond the frame: as in stage 0
        const bool inside = k.x < views[v].camera.width / 2.0;
        if (!inside) {
          EXPECT_EQ(k.score, 0.0) << k.x << ", " << k.y;
          ++lost;
        } else {
          kept += k.score > 0;
        }
      }
    }
  }
  EXPECT_GT(kept, 0);
  EXPECT_GT(lost, 0);
  EXPECT_FALSE(same_keypoints(hypotheses[0], hypotheses[1]));

  request.prior_masks = nullptr;
  EXPECT_THROW(source.imagine(request), Error);
}

TEST(TemplateSource, DescribesTheChoiceAndSaysNoImageModelWasInvolved) {
  const TemplateSource source(standin(), "sit on the bench", options_with(0.01, 0.05, 0.2));
  EXPECT_EQ(source.mode(), "template");
  EXPECT_EQ(source.keypoint_layout(), "halpe26");
  const nlohmann::json d = source.describe();
  EXPECT_EQ(d["mode"], "template");
  EXPECT_EQ(d["template"], "sit_bench");
  EXPECT_EQ(d["pose"], "sit");
  EXPECT_EQ(d["support"], "seat");
  EXPECT_EQ(d["fallback"], false);
  EXPECT_TRUE(d["alternatives"].is_array());
  EXPECT_FALSE(d["description"].get<std::string>().empty());
  EXPECT_NE(d["reason"].get<std::string>().find("bench"), std::string::npos);
  EXPECT_NE(d["note"].get<std::string>().find("no image model was involved"), std::string::npos);

  const TemplateSource fallback(standin(), "the quick brown fox", options_with(0.01, 0.05, 0.2));
  EXPECT_EQ(fallback.describe()["fallback"], true);
  EXPECT_EQ(fallback.describe()["template"], "stand");
}

TEST(TemplateSource, ReadsItsConfigAndAForcedTemplate) {
  Config config = small_config();
  const TemplateOptions defaults = TemplateOptions::from_config(config);
  EXPECT_EQ(defaults.template_name, "");
  EXPECT_DOUBLE_EQ(defaults.corruption.noise_sigma, config.number("imagine.template.noise_sigma"));
  EXPECT_DOUBLE_EQ(defaults.corruption.dropout_fraction, config.number("imagine.template.dropout_fraction"));
  EXPECT_DOUBLE_EQ(defaults.corruption.outlier_view_fraction, config.number("imagine.template.outlier_view_fraction"));
  EXPECT_EQ(defaults.render.samples_per_pixel, render::RenderSettings::from_config(config).samples_per_pixel);

  config.set("imagine.template.name", "stand");
  const TemplateSource forced(standin(), "sit on the bench", TemplateOptions::from_config(config));
  EXPECT_EQ(forced.choice().chosen->name, "stand");
  EXPECT_NE(forced.describe()["reason"].get<std::string>().find("imagine.template.name"), std::string::npos);

  config.set("imagine.template.name", "cartwheel");
  try {
    TemplateOptions::from_config(config);
    FAIL() << "an unknown template was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().field, "imagine.template.name");
  }
  Config bad = small_config();
  bad.set("imagine.template.dropout_fraction", "1.5");
  try {
    TemplateOptions::from_config(bad);
    FAIL() << "a dropout fraction of 1.5 was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().field, "imagine.template.dropout_fraction");
  }
}

}  // namespace
}  // namespace genzi::imagine
