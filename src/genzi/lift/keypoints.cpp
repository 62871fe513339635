#include "genzi/lift/keypoints.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "genzi/body/vertex_joints.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"

namespace genzi::lift {
namespace {

using nlohmann::json;

// Halpe-26 points the fitting pairs name that other layouts lack or number differently.
constexpr int64_t kHalpeNeck = 18;
constexpr int64_t kHalpeHip = 19;
constexpr int64_t kHalpeLeftBigToe = 20;
constexpr int64_t kHalpeRightBigToe = 21;
constexpr int64_t kCocoLeftShoulder = 5, kCocoRightShoulder = 6, kCocoLeftHip = 11, kCocoRightHip = 12;
constexpr int64_t kWholeBodyLeftBigToe = 17, kWholeBodyRightBigToe = 20;  // its feet block starts at 17
constexpr int64_t kNumCocoBody = 17;  // Halpe's first 17 points are COCO-17's, in the same order

std::array<body::JointKeypointPair, kNumFitTargets> fit_pairs() {
  std::array<body::JointKeypointPair, kNumFitTargets> pairs{};
  std::copy(body::kTorsoPairs.begin(), body::kTorsoPairs.end(), pairs.begin());
  std::copy(body::kLimbPairs.begin(), body::kLimbPairs.end(), pairs.begin() + kNumTorsoTargets);
  return pairs;
}

// Reading with errors that name the file and the JSON path of the field.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const json& member(const json& object, const std::string& key, const std::string& where) const {
    const std::string path = where.empty() ? key : where + "." + key;
    if (!object.is_object()) fail("not an object", where.empty() ? "(top level)" : where, object.dump(), "a JSON object");
    if (!object.contains(key)) fail("missing field", path, "", "the field to be present");
    return object.at(key);
  }
  const json& list(const json& object, const std::string& key, const std::string& where) const {
    const json& value = member(object, key, where);
    if (!value.is_array()) fail("not a list", where.empty() ? key : where + "." + key, abbreviated(value), "a JSON list");
    return value;
  }
  double number(const json& value, const std::string& where) const {
    if (!value.is_number()) fail("not a number", where, abbreviated(value), "a number");
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail("not a finite number", where, value.dump(), "a finite number");
    return x;
  }
  int id(const json& value, const std::string& where) const {
    if (!value.is_number_integer() || value.get<int64_t>() < 0 || value.get<int64_t>() > 999999) {
      fail("not a valid id", where, abbreviated(value), "an integer in [0, 999999]");
    }
    return value.get<int>();
  }
  std::string text(const json& value, const std::string& where) const {
    if (!value.is_string()) fail("not a string", where, abbreviated(value), "a string");
    return value.get<std::string>();
  }
  [[noreturn]] void fail(const std::string& message, const std::string& field, const std::string& value,
                         const std::string& expected) const {
    throw Error(message, {.file = file_, .field = field, .value = value, .expected = expected});
  }

 private:
  static std::string abbreviated(const json& value) {
    std::string text = value.dump();
    if (text.size() > 60) text = text.substr(0, 57) + "...";
    return text;
  }
  std::string file_;
};

std::string index_path(const std::string& list, std::size_t k) { return list + "[" + std::to_string(k) + "]"; }

Keypoint2d read_keypoint(const Reader& in, const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3) in.fail("not a keypoint", where, value.dump(), "[x, y, score]");
  Keypoint2d k{in.number(value[0], where + "[0]"), in.number(value[1], where + "[1]"), in.number(value[2], where + "[2]")};
  if (k.score < 0) in.fail("negative score", where + "[2]", value[2].dump(), "a score >= 0");
  return k;
}

ViewKeypoints read_view(const Reader& in, const json& value, const std::string& where, std::size_t count) {
  ViewKeypoints view;
  view.view = in.id(in.member(value, "view", where), where + ".view");
  const std::string list_path = where + ".keypoints";
  const json& points = in.list(value, "keypoints", where);
  if (points.size() != count) {
    in.fail("wrong number of keypoints", list_path, std::to_string(points.size()), std::to_string(count) + " for the layout");
  }
  view.keypoints.reserve(count);
  for (std::size_t k = 0; k < count; ++k) view.keypoints.push_back(read_keypoint(in, points[k], index_path(list_path, k)));
  return view;
}

json keypoint_list(const ViewKeypoints& view) {
  json list = json::array();
  for (const Keypoint2d& k : view.keypoints) list.push_back(json::array({k.x, k.y, k.score}));
  return list;
}

// The detection's version of Halpe-26 point `halpe` (one of those the fitting pairs use).
// Whether `layout` has (or can make, as a midpoint) the Halpe-26 point `halpe`.
bool layout_has_point(std::string_view layout, int64_t halpe) {
  if (layout == "halpe26" || layout == "halpe68" || halpe < kNumCocoBody) return true;
  if (halpe == kHalpeHip || halpe == kHalpeNeck) return true;
  return layout == "coco_wholebody133" && (halpe == kHalpeLeftBigToe || halpe == kHalpeRightBigToe);
}

Keypoint2d halpe_point(std::string_view layout, const std::vector<Keypoint2d>& points, int64_t halpe) {
  if (!layout_has_point(layout, halpe)) return Keypoint2d{};  // COCO-17's big toes: not detected
  const bool halpe_layout = layout == "halpe26" || layout == "halpe68";
  if (halpe_layout || halpe < kNumCocoBody) return points[std::size_t(halpe)];
  const auto midpoint = [&](int64_t a, int64_t b) {
    const Keypoint2d& p = points[std::size_t(a)];
    const Keypoint2d& q = points[std::size_t(b)];
    return Keypoint2d{0.5 * (p.x + q.x), 0.5 * (p.y + q.y), std::min(p.score, q.score)};
  };
  if (halpe == kHalpeHip) return midpoint(kCocoLeftHip, kCocoRightHip);
  if (halpe == kHalpeNeck) return midpoint(kCocoLeftShoulder, kCocoRightShoulder);
  return points[std::size_t(halpe == kHalpeLeftBigToe ? kWholeBodyLeftBigToe : kWholeBodyRightBigToe)];
}

}  // namespace

std::array<int64_t, kNumFitTargets> fit_target_joints() {
  std::array<int64_t, kNumFitTargets> joints{};
  const auto pairs = fit_pairs();
  for (int i = 0; i < kNumFitTargets; ++i) joints[std::size_t(i)] = pairs[std::size_t(i)].smplx_joint;
  return joints;
}

std::vector<std::string> fit_targets_without_keypoint(std::string_view layout) {
  std::vector<std::string> missing;
  for (const body::JointKeypointPair& pair : fit_pairs())
    if (!layout_has_point(layout, pair.halpe_keypoint))
      missing.emplace_back(body::kJointNames[std::size_t(pair.smplx_joint)]);
  return missing;
}

KeypointFile read_keypoints_json(const std::filesystem::path& path) {
  const std::string bytes = read_file(path);
  json root;
  try {
    root = json::parse(bytes);
  } catch (const json::exception& e) {  // parse errors, and numbers beyond double's range
    throw Error("not valid JSON", {.file = path.string(), .value = e.what()});
  }
  const Reader in(path.string());
  KeypointFile file;
  file.layout = in.text(in.member(root, "layout", ""), "layout");
  const body::KeypointLayout* layout = nullptr;
  for (const body::KeypointLayout& known : body::keypoint_layouts()) {
    if (known.name == file.layout) layout = &known;
  }
  if (!layout) in.fail("unknown keypoint layout", "layout", file.layout, "halpe26, halpe68, coco17 or coco_wholebody133");

  const json& hypotheses = in.list(root, "hypotheses", "");
  std::set<int> hypothesis_ids;
  for (std::size_t h = 0; h < hypotheses.size(); ++h) {
    const std::string where = index_path("hypotheses", h);
    KeypointHypothesis hypothesis;
    hypothesis.id = in.id(in.member(hypotheses[h], "id", where), where + ".id");
    if (!hypothesis_ids.insert(hypothesis.id).second) {
      in.fail("duplicate hypothesis id", where + ".id", std::to_string(hypothesis.id), "ids unique in the file");
    }
    const json& views = in.list(hypotheses[h], "views", where);
    std::set<int> view_ids;
    for (std::size_t v = 0; v < views.size(); ++v) {
      const std::string view_where = index_path(where + ".views", v);
      ViewKeypoints view = read_view(in, views[v], view_where, layout->keypoints.size());
      if (!view_ids.insert(view.view).second) {
        in.fail("duplicate view id in one hypothesis", view_where + ".view", std::to_string(view.view), "one entry per view");
      }
      hypothesis.views.push_back(std::move(view));
    }
    file.hypotheses.push_back(std::move(hypothesis));
  }
  return file;
}

void write_keypoints_json(const std::filesystem::path& path, const KeypointFile& file) {
  const body::KeypointLayout& layout = body::keypoint_layout(file.layout);
  json hypotheses = json::array();
  for (const KeypointHypothesis& hypothesis : file.hypotheses) {
    json views = json::array();
    for (const ViewKeypoints& view : hypothesis.views) {
      require(view.keypoints.size() == layout.keypoints.size(), "wrong number of keypoints",
              {.file = path.string(), .field = "view " + std::to_string(view.view), .value = std::to_string(view.keypoints.size()),
               .expected = std::to_string(layout.keypoints.size()) + " for " + file.layout});
      views.push_back({{"view", view.view}, {"keypoints", keypoint_list(view)}});
    }
    hypotheses.push_back({{"id", hypothesis.id}, {"views", views}});
  }
  const json root = {{"layout", file.layout}, {"hypotheses", hypotheses}};
  write_file_atomically(path, root.dump(1) + "\n");
}

ViewTargets fit_targets(const body::KeypointLayout& layout, const ViewKeypoints& keypoints, double image_size) {
  bool known = false;
  for (const body::KeypointLayout& candidate : body::keypoint_layouts()) {
    known = known || (candidate.name == layout.name && candidate.keypoints.size() == layout.keypoints.size());
  }
  require(known, "unknown keypoint layout", {.field = "layout", .value = std::string(layout.name),
                                               .expected = "halpe26, halpe68, coco17 or coco_wholebody133"});
  require(keypoints.keypoints.size() == layout.keypoints.size(), "wrong number of keypoints",
          {.field = "view " + std::to_string(keypoints.view), .value = std::to_string(keypoints.keypoints.size()),
           .expected = std::to_string(layout.keypoints.size()) + " for " + std::string(layout.name)});
  require(std::isfinite(image_size) && image_size > 0, "the image size must be positive",
          {.field = "image_size", .value = std::to_string(image_size), .expected = "> 0"});
  ViewTargets targets;
  targets.view = keypoints.view;
  const auto pairs = fit_pairs();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const Keypoint2d k = halpe_point(layout.name, keypoints.keypoints, pairs[i].halpe_keypoint);
    targets.xy[i] = Eigen::Vector2d(k.x, k.y) / image_size;
    targets.score[i] = k.score;
  }
  return targets;
}

bool accept_view(const ViewTargets& targets, const AcceptanceRule& rule) {
  const auto detected = std::count_if(targets.score.begin(), targets.score.end(),
                                      [&](double score) { return score >= rule.score_thresh; });
  return detected >= rule.min_joints;
}

}  // namespace genzi::lift
