#include "genzi/lift/keypoints.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "genzi/core/atomic_file.h"
#include "test_errors.h"
#include "test_paths.h"

namespace genzi::lift {
namespace {

namespace fs = std::filesystem;

// Point k of a detection sits at (10 k, 10 k + 1) with score k / 100, so every mapping is checkable.
ViewKeypoints indexed_detection(int view, std::size_t count) {
  ViewKeypoints v;
  v.view = view;
  for (std::size_t k = 0; k < count; ++k) v.keypoints.push_back({10.0 * double(k), 10.0 * double(k) + 1, double(k) / 100});
  return v;
}

// The Halpe-26 index each target is fitted to (spec 5.4), torso then limbs.
constexpr std::array<int, kNumFitTargets> kHalpeOfTarget = {19, 11, 12, 18, 5, 6, 13, 14, 15, 16, 20, 21, 0, 7, 8, 9, 10};

TEST(Keypoints, TargetJointsAreTheReferencePairs) {
  const std::array<int64_t, kNumFitTargets> expected = {0, 1, 2, 12, 16, 17, 4, 5, 7, 8, 10, 11, 15, 18, 19, 20, 21};
  EXPECT_EQ(fit_target_joints(), expected);
}

TEST(Keypoints, HalpeLayoutsUseTheirPointsDirectly) {
  for (const char* name : {"halpe26", "halpe68"}) {
    const body::KeypointLayout& layout = body::keypoint_layout(name);
    const ViewTargets t = fit_targets(layout, indexed_detection(4, layout.keypoints.size()), 512);
    EXPECT_EQ(t.view, 4);
    for (int i = 0; i < kNumFitTargets; ++i) {
      const int h = kHalpeOfTarget[std::size_t(i)];
      EXPECT_DOUBLE_EQ(t.xy[std::size_t(i)].x(), 10.0 * h / 512) << name << " target " << i;
      EXPECT_DOUBLE_EQ(t.xy[std::size_t(i)].y(), (10.0 * h + 1) / 512) << name << " target " << i;
      EXPECT_DOUBLE_EQ(t.score[std::size_t(i)], h / 100.0) << name << " target " << i;
    }
  }
}

TEST(Keypoints, CocoLayoutsTakeHipAndNeckMidpointsWithTheSmallerScore) {
  for (const char* name : {"coco17", "coco_wholebody133"}) {
    const body::KeypointLayout& layout = body::keypoint_layout(name);
    ViewKeypoints d = indexed_detection(0, layout.keypoints.size());
    d.keypoints[11].score = 0.9;  // left hip above right hip (0.12)
    d.keypoints[6].score = 0.02;  // right shoulder below left shoulder (0.05)
    const ViewTargets t = fit_targets(layout, d, 100);
    EXPECT_DOUBLE_EQ(t.xy[0].x(), 0.5 * (110 + 120) / 100) << name;  // pelvis <- mid-hip
    EXPECT_DOUBLE_EQ(t.xy[0].y(), 0.5 * (111 + 121) / 100) << name;
    EXPECT_DOUBLE_EQ(t.score[0], 0.12) << name;
    EXPECT_DOUBLE_EQ(t.xy[3].x(), 0.5 * (50 + 60) / 100) << name;  // neck <- mid-shoulder
    EXPECT_DOUBLE_EQ(t.score[3], 0.02) << name;
    // Points COCO-17 shares with Halpe-26 keep their index.
    EXPECT_DOUBLE_EQ(t.xy[1].x(), 110.0 / 100) << name;           // left hip
    EXPECT_DOUBLE_EQ(t.score[12], 0.0) << name;                   // head <- nose, score 0 / 100
    EXPECT_DOUBLE_EQ(t.xy[16].y(), 101.0 / 100) << name;          // right wrist
  }
  const ViewTargets coco = fit_targets(body::keypoint_layout("coco17"), indexed_detection(0, 17), 100);
  EXPECT_EQ(coco.score[10], 0.0);  // no big toes in COCO-17
  EXPECT_EQ(coco.score[11], 0.0);
  const ViewTargets whole = fit_targets(body::keypoint_layout("coco_wholebody133"), indexed_detection(0, 133), 100);
  EXPECT_DOUBLE_EQ(whole.xy[10].x(), 170.0 / 100);  // left foot <- left_big_toe (17)
  EXPECT_DOUBLE_EQ(whole.score[10], 0.17);
  EXPECT_DOUBLE_EQ(whole.xy[11].x(), 200.0 / 100);  // right foot <- right_big_toe (20)
  EXPECT_DOUBLE_EQ(whole.score[11], 0.20);
}

TEST(Keypoints, FitTargetsRejectsWrongCountsAndUnknownLayouts) {
  const body::KeypointLayout& halpe = body::keypoint_layout("halpe26");
  test::expect_error([&] { fit_targets(halpe, indexed_detection(3, 17), 512); }, {"wrong number of keypoints", "view 3", "26"});
  const body::KeypointLayout made_up{"openpose25", halpe.keypoints.first(25)};
  test::expect_error([&] { fit_targets(made_up, indexed_detection(0, 25), 512); }, {"unknown keypoint layout", "openpose25"});
  test::expect_error([&] { fit_targets(halpe, indexed_detection(0, 26), 0); }, {"image size"});
}

TEST(Keypoints, AcceptanceNeedsMinJointsAtTheThreshold) {
  ViewTargets t;
  t.score.fill(0.1);
  for (int i = 0; i < 12; ++i) t.score[std::size_t(i)] = 0.25;  // exactly at the threshold counts
  const AcceptanceRule rule{};
  EXPECT_FALSE(accept_view(t, rule));
  t.score[12] = 0.25;
  EXPECT_TRUE(accept_view(t, rule));
  t.score[12] = std::nextafter(0.25, 0.0);
  EXPECT_FALSE(accept_view(t, rule));
  EXPECT_TRUE(accept_view(t, {.score_thresh = 0.25, .min_joints = 12}));
  EXPECT_FALSE(accept_view(t, {.score_thresh = 0.3, .min_joints = 1}));
}

TEST(Keypoints, OnlyCocoSeventeenLacksFitTargets) {
  EXPECT_EQ(fit_targets_without_keypoint("coco17"), (std::vector<std::string>{"left_foot", "right_foot"}));
  for (const char* layout : {"halpe26", "halpe68", "coco_wholebody133"})
    EXPECT_TRUE(fit_targets_without_keypoint(layout).empty()) << layout;
}

TEST(Keypoints, CocoSeventeenCanPassWithoutToes) {
  ViewKeypoints d = indexed_detection(0, 17);
  for (Keypoint2d& k : d.keypoints) k.score = 0.8;
  EXPECT_TRUE(accept_view(fit_targets(body::keypoint_layout("coco17"), d, 512), {}));
  d.keypoints[13].score = d.keypoints[14].score = d.keypoints[0].score = 0.0;  // knees and nose: 12 of 17 left
  EXPECT_FALSE(accept_view(fit_targets(body::keypoint_layout("coco17"), d, 512), {}));
}

TEST(Keypoints, FileRoundTrip) {
  KeypointFile file;
  file.layout = "coco17";
  file.hypotheses.push_back({.id = 0, .views = {indexed_detection(0, 17), indexed_detection(5, 17)}});
  file.hypotheses.push_back({.id = 7, .views = {indexed_detection(2, 17)}});
  file.hypotheses[1].views[0].keypoints[3] = {-12.25, 1e6, 1.5};
  const fs::path path = test::scratch_dir("keypoints_round_trip") / "kp.json";
  write_keypoints_json(path, file);
  const KeypointFile back = read_keypoints_json(path);
  EXPECT_EQ(back.layout, "coco17");
  ASSERT_EQ(back.hypotheses.size(), 2u);
  for (std::size_t h = 0; h < 2; ++h) {
    EXPECT_EQ(back.hypotheses[h].id, file.hypotheses[h].id);
    ASSERT_EQ(back.hypotheses[h].views.size(), file.hypotheses[h].views.size());
    for (std::size_t v = 0; v < file.hypotheses[h].views.size(); ++v) {
      const ViewKeypoints& a = file.hypotheses[h].views[v];
      const ViewKeypoints& b = back.hypotheses[h].views[v];
      EXPECT_EQ(a.view, b.view);
      ASSERT_EQ(b.keypoints.size(), 17u);
      for (std::size_t k = 0; k < 17; ++k) {
        EXPECT_EQ(a.keypoints[k].x, b.keypoints[k].x);
        EXPECT_EQ(a.keypoints[k].y, b.keypoints[k].y);
        EXPECT_EQ(a.keypoints[k].score, b.keypoints[k].score);
      }
    }
  }
}

// One view of a valid halpe26 file, with `keypoints` as the view's list.
std::string one_view(const std::string& keypoints, const std::string& extra_view = "") {
  return R"({"layout": "halpe26", "hypotheses": [{"id": 0, "views": [{"view": 1, "keypoints": )" + keypoints + "}" +
         extra_view + "]}]}";
}

std::string points(int count, const std::string& third = "[1, 2, 0.5]") {
  std::string list = "[" + third;
  for (int k = 1; k < count; ++k) list += ", [1, 2, 0.5]";
  return list + "]";
}

TEST(Keypoints, MalformedFilesNameTheFileAndField) {
  const fs::path dir = test::scratch_dir("keypoints_malformed");
  const auto expect = [&](const std::string& name, const std::string& text, std::initializer_list<std::string> parts) {
    const fs::path path = dir / (name + ".json");
    write_file_atomically(path, text);
    std::vector<std::string> all(parts);
    all.push_back(path.string());
    const std::string message = test::error_of([&] { read_keypoints_json(path); });
    EXPECT_FALSE(message.empty()) << name << " was accepted";
    for (const std::string& part : all) EXPECT_NE(message.find(part), std::string::npos) << name << ": " << message << " lacks " << part;
  };
  expect("not_json", "{\"layout\": ", {"not valid JSON"});
  expect("no_layout", R"({"hypotheses": []})", {"'layout'", "missing"});
  expect("unknown_layout", R"({"layout": "openpose25", "hypotheses": []})", {"'layout'", "openpose25"});
  expect("no_hypotheses", R"({"layout": "halpe26"})", {"'hypotheses'"});
  expect("no_id", R"({"layout": "halpe26", "hypotheses": [{"views": []}]})", {"'hypotheses[0].id'"});
  expect("no_keypoints", R"({"layout": "halpe26", "hypotheses": [{"id": 0, "views": [{"view": 1}]}]})",
         {"'hypotheses[0].views[0].keypoints'", "missing"});
  expect("wrong_count", one_view(points(25)), {"'hypotheses[0].views[0].keypoints'", "25", "26"});
  expect("non_finite", one_view(points(26, "[1, 1e999, 0.5]")), {"not valid JSON", "1e999"});
  expect("not_a_number", one_view(points(26, "[1, \"a\", 0.5]")), {"'hypotheses[0].views[0].keypoints[0][1]'"});
  expect("negative_score", one_view(points(26, "[1, 2, -0.1]")), {"'hypotheses[0].views[0].keypoints[0][2]'", "negative"});
  expect("short_point", one_view(points(26, "[1, 2]")), {"'hypotheses[0].views[0].keypoints[0]'"});
  expect("duplicate_view", one_view(points(26), R"(, {"view": 1, "keypoints": )" + points(26) + "}"),
         {"'hypotheses[0].views[1].view'", "duplicate"});
  expect("negative_view", R"({"layout": "halpe26", "hypotheses": [{"id": 0, "views": [{"view": -1, "keypoints": []}]}]})",
         {"'hypotheses[0].views[0].view'"});
  expect("duplicate_hypothesis", R"({"layout": "halpe26", "hypotheses": [{"id": 2, "views": []}, {"id": 2, "views": []}]})",
         {"'hypotheses[1].id'", "duplicate"});
  const std::string missing = test::error_of([&] { read_keypoints_json(dir / "absent.json"); });
  EXPECT_NE(missing.find((dir / "absent.json").string()), std::string::npos) << missing;
}

}  // namespace
}  // namespace genzi::lift
