#include "genzi/lift/synthetic_cases.h"

#include <torch/torch.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/lift/keypoints.h"
#include "genzi/scene/builtin_room.h"
#include "genzi/scene/import.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf_build.h"
#include "genzi/views/select.h"

namespace genzi::lift {

namespace {

const scene::RoomAnchor& room_anchor(const std::string& name) {
  for (const scene::RoomAnchor& anchor : scene::builtin_room_anchors())
    if (anchor.name == name) return anchor;
  throw Error("the built-in room has no such anchor", {.field = "anchor", .value = name});
}

// A case on a built-in room anchor. `head_first` turns the facing into a head direction for lying (the room's
// bed faces +x, away from its headboard).
SyntheticCaseSpec room_case(std::string name, std::string prompt, const std::string& anchor_name, std::string pose,
                            std::string decoy, bool head_first = false, double setback = 0) {
  const scene::RoomAnchor& anchor = room_anchor(anchor_name);
  return {std::move(name), std::move(prompt), kBuiltinRoomScene, std::move(pose), anchor.point,
          head_first ? Eigen::Vector3d(-anchor.facing) : anchor.facing, std::move(decoy), setback};
}

std::vector<SyntheticCaseSpec> all_specs() {
  std::vector<SyntheticCaseSpec> specs;
  specs.push_back(room_case("room_bench_sit", "sit on the bench", "bench_seat", "sit", "stand"));
  specs.push_back(room_case("room_chair_sit", "sit on the chair", "chair_seat", "sit", "stand"));
  specs.push_back(room_case("room_bed_lie", "lie on the bed", "bed_top", "lie_back", "sit", true));
  specs.push_back(room_case("room_stairs_stand", "climb the stairs", "stairs_step1", "stand_stairs", "sit", false, 0.17));
  // Third-party scenes (../shared/scenes/INDEX.md beside the checkout); points and directions in file coordinates (y up).
  specs.push_back({"fzk_armchair_sit", "sit in the armchair", "fzk_haus/fzk_haus.glb", "sit", {10.84, 0.42, -2.53},
                   {-1, 0, 0}, "stand", 0});
  specs.push_back({"fzk_bed_lie", "lie on the double bed", "fzk_haus/fzk_haus.glb", "lie_back", {8.67, 0.50, -7.67},
                   {0, 0, -1}, "sit", 0});
  specs.push_back({"weight_bench_lie", "lie on the weight bench", "weight_bench_set/scene.gltf", "lie_back",
                   {1.5, 65.1, -50.8}, {0, 0, -1}, "sit", 0});
  // The temple's treads are about 0.75 units deep and 0.3-0.5 high: the tall-step pose, the supporting ankle
  // 10 cm ahead of the tread's centre so that the raised foot reaches the next tread and the toes clear the riser.
  specs.push_back({"temple_stairs_stand", "climb the front stairs", "japanese_temple/japanese_temple.glb",
                   "stand_high_step", {0, 0.60, 12.4}, {0, 0, -1}, "sit", -0.10});
  return specs;
}

// The plausible height of the reference joints above the anchor point, per anchor rule (m).
std::pair<double, double> anchor_height_range(PoseAnchor anchor) {
  switch (anchor) {
    case PoseAnchor::seat: return {0.03, 0.30};  // pelvis joint over the seat
    case PoseAnchor::back: return {0.03, 0.30};  // pelvis joint over the mattress or pad
    case PoseAnchor::feet: return {0.00, 0.30};  // ankles over the floor or step
  }
  return {0, 0};
}

float min_sdf(const scene::SdfGrid& sdf, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3f& shift) {
  float lowest = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& v : vertices) lowest = std::min(lowest, scene::sample(sdf, v + shift));
  return lowest;
}

Eigen::Vector3d reference_point(const GroundTruthBody& body, const SyntheticPose& pose) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int joint : pose.reference_joints) sum += body.joints.row(joint).transpose();
  return sum / double(pose.reference_joints.size());
}

// The vertical shift that leaves kPlacementClearance between the body and what is under it, by bisection between
// the reference joints 35 cm above and 20 cm below the point (`reference_z`: their height before the shift).
double drop_height(const SyntheticCase& c, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3f& base,
                   double reference_z) {
  auto clearance = [&](double dz) { return min_sdf(c.sdf, vertices, base + Eigen::Vector3f(0, 0, float(dz))); };
  double above = c.point_world.z() + 0.35 - reference_z, below = c.point_world.z() - 0.2 - reference_z;
  require(clearance(above) >= kPlacementClearance, "the ground truth touches geometry 35 cm above its anchor",
          {.field = c.spec.name, .value = fmt::format("min SDF {:.4f} m", clearance(above)),
           .expected = "free space above the anchor point: fix the case's point or direction"});
  require(clearance(below) < kPlacementClearance, "nothing supports the ground truth within 20 cm below its anchor",
          {.field = c.spec.name, .expected = "a surface under the anchor point"});
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (above + below);
    (clearance(mid) >= kPlacementClearance ? above : below) = mid;
  }
  return above;
}

// Places the ground truth facing `direction` (world, horizontal) and checks it; throws genzi::Error if it fails.
void place_truth(SyntheticCase& c, const body::BodyModel& model, const Eigen::Vector3d& direction) {
  const SyntheticCaseSpec& spec = c.spec;
  const SyntheticPose& pose = synthetic_pose(spec.pose);
  const Eigen::Matrix3d orientation = anchor_orientation(pose.anchor, direction);
  const GroundTruthBody unplaced = pose_body(model, spec.pose, orientation, Eigen::Vector3d::Zero());
  const Eigen::Vector3d reference = reference_point(unplaced, pose) + spec.setback * direction;
  const Eigen::Vector3f base(float(c.point_world.x() - reference.x()), float(c.point_world.y() - reference.y()), 0.f);
  const double dz = drop_height(c, unplaced.vertices, base, reference.z());
  c.truth = pose_body(model, spec.pose, orientation, Eigen::Vector3d(base.x(), base.y(), dz));
  c.decoy_joints = pose_body(model, spec.decoy_pose, orientation, c.truth.transl).fit_joints;

  c.placement = eval::physical_metrics(c.sdf, c.truth.vertices);
  c.anchor_height = reference_point(c.truth, pose).z() - c.point_world.z();
  const auto [lo, hi] = anchor_height_range(pose.anchor);
  const std::string where = fmt::format("min SDF {:.4f} m, non-collision {:.4f}, reference joints {:.3f} m above the point",
                                        c.placement.min_psi, c.placement.non_collision, c.anchor_height);
  require(c.placement.non_collision >= 0.99 && c.placement.min_psi >= 0.0 && c.placement.min_psi <= 0.02 &&
              c.anchor_height >= lo && c.anchor_height <= hi,
          "a benchmark case's ground truth is not contact-correct and penetration-free",
          {.field = spec.name, .value = where,
           .expected = fmt::format("non-collision >= 0.99, min SDF in [0, 0.02] m, reference joints {}..{} m above",
                                   lo, hi)});
  log::info(fmt::format("case {}: {} in {} ({} = {} m), {} views, direction ({:.2f}, {:.2f}); {}", spec.name, spec.pose,
                        spec.scene, c.unit, c.metres_per_unit, c.views.size(), direction.x(), direction.y(), where));
}

}  // namespace

const std::vector<SyntheticCaseSpec>& synthetic_case_specs() {
  static const std::vector<SyntheticCaseSpec> specs = all_specs();
  return specs;
}

std::vector<SyntheticCaseSpec> select_case_specs(const std::vector<std::string>& filters) {
  std::vector<SyntheticCaseSpec> chosen;
  for (const std::string& filter : filters) {
    const bool any = std::any_of(synthetic_case_specs().begin(), synthetic_case_specs().end(),
                                 [&](const SyntheticCaseSpec& s) { return s.name.find(filter) != std::string::npos; });
    std::string names;
    for (const SyntheticCaseSpec& s : synthetic_case_specs()) names += (names.empty() ? "" : ", ") + s.name;
    require(any, "no benchmark case matches the filter", {.field = "--cases", .value = filter, .expected = names});
  }
  for (const SyntheticCaseSpec& s : synthetic_case_specs()) {
    const bool wanted = filters.empty() || std::any_of(filters.begin(), filters.end(), [&](const std::string& f) {
                          return s.name.find(f) != std::string::npos;
                        });
    if (wanted) chosen.push_back(s);
  }
  return chosen;
}

GroundTruthBody pose_body(const body::BodyModel& model, const std::string& pose_name, const Eigen::Matrix3d& orientation,
                          const Eigen::Vector3d& transl) {
  const SyntheticPose& pose = synthetic_pose(pose_name);
  const auto options = model.data().v_template.options();
  const Eigen::AngleAxisd rotation(orientation);
  const Eigen::Vector3d axis_angle = rotation.angle() * rotation.axis();
  GroundTruthBody body;
  body.pose = pose_name;
  body.orientation = orientation;
  body.transl = transl;
  body.body_pose = pose.body_pose_flat();

  torch::NoGradGuard no_grad;
  body::BodyParams params;
  params.global_orient = torch::tensor({axis_angle.x(), axis_angle.y(), axis_angle.z()}, torch::kFloat64)
                             .reshape({1, 3}).to(options);
  params.body_pose = torch::tensor(body.body_pose, torch::kFloat64).reshape({1, -1}).to(options);
  params.transl = torch::tensor({transl.x(), transl.y(), transl.z()}, torch::kFloat64).reshape({1, 3}).to(options);
  const body::BodyOutput out = model.forward(params);
  const at::Tensor vertices = out.vertices[0].to(torch::kCPU, torch::kFloat32).contiguous();
  const at::Tensor joints = out.joints[0].to(torch::kCPU, torch::kFloat64).contiguous();
  const auto v = vertices.accessor<float, 2>();
  body.vertices.resize(std::size_t(vertices.size(0)));
  for (int64_t i = 0; i < vertices.size(0); ++i) body.vertices[std::size_t(i)] = {v[i][0], v[i][1], v[i][2]};
  const auto j = joints.accessor<double, 2>();
  body.joints.resize(joints.size(0), 3);
  for (int64_t i = 0; i < joints.size(0); ++i) body.joints.row(i) << j[i][0], j[i][1], j[i][2];
  const auto targets = fit_target_joints();
  for (std::size_t k = 0; k < targets.size(); ++k) body.fit_joints[k] = body.joints.row(targets[k]).transpose();
  return body;
}

SyntheticCase build_case(const SyntheticCaseSpec& spec, const body::BodyModel& model, const Config& config,
                         const std::filesystem::path& scenes_dir) {
  SyntheticCase c;
  c.spec = spec;
  scene::Scene scene;
  if (spec.scene == kBuiltinRoomScene) {
    scene = scene::make_builtin_room();
    c.scene_path = kBuiltinRoomScene;
  } else {
    const std::filesystem::path path = scenes_dir / spec.scene;
    require(std::filesystem::exists(path), "a benchmark case's scene file is missing",
            {.file = path.string(), .field = spec.name,
             .expected = "the shared scenes (--scenes DIR), or --cases naming only the built-in room cases"});
    scene = scene::load_scene(path, {.unit = config.text("scene.unit"), .up = config.text("scene.up")});
    c.scene_path = path.string();
  }
  c.unit = scene.normalization.unit;
  c.metres_per_unit = scene.normalization.metres_per_unit;
  c.unit_reason = scene.normalization.unit_reason;
  c.point_world = scene.normalization.to_world(spec.point_file);
  const Eigen::Vector3d direction_world =
      scene.normalization.file_to_world.topLeftCorner<3, 3>() * spec.direction_file;

  const scene::RayIndex index(scene.mesh);
  const std::vector<double> box = config.numbers("sdf.box_size");
  require(box.size() == 3, "the SDF box needs three sizes", {.field = "sdf.box_size", .expected = "[x, y, z] (metres)"});
  c.sdf = scene::build_sdf(index, c.point_world, Eigen::Vector3d(box[0], box[1], box[2]), config.number("sdf.voxel_size"),
                           scene::parse_sign_method(config.text("sdf.sign")), float(config.number("sdf.sign_reach")));
  c.views = views::select_views(scene, index, spec.point_file, views::ViewOptions::from_config(config)).views;

  // The spec's direction first; if the body does not fit the furniture that way (an armrest, a backrest), the
  // other seven yaws in 45-degree steps, nearest first. The direction used is recorded and logged.
  const Eigen::Vector3d hint = Eigen::Vector3d(direction_world.x(), direction_world.y(), 0).normalized();
  std::string failures;
  for (double yaw_deg : {0.0, 45.0, -45.0, 90.0, -90.0, 135.0, -135.0, 180.0}) {
    const Eigen::Vector3d direction = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()) * hint;
    try {
      place_truth(c, model, direction);
      c.direction_world = direction;
      c.yaw_from_spec_deg = yaw_deg;
      if (yaw_deg != 0.0)
        log::warn(fmt::format("case {}: placed turned {} degrees from its direction; that way: {}", spec.name, yaw_deg,
                              failures));
      return c;
    } catch (const Error& e) {
      if (failures.empty()) failures = e.what();
    }
  }
  throw Error("a benchmark case's ground truth fits no direction", {.field = spec.name, .value = failures});
}


}  // namespace genzi::lift
