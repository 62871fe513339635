#include "genzi/lift/placement.h"

#include <torch/types.h>
#include <torch/utils.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

#include "genzi/core/error.h"
#include "genzi/lift/keypoints.h"

namespace genzi::lift {

namespace {

float min_sdf(const scene::SdfGrid& sdf, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3f& shift) {
  float lowest = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& v : vertices) lowest = std::min(lowest, scene::sample(sdf, v + shift));
  return lowest;
}

Eigen::Vector3d reference_point(const PosedBody& body, const SyntheticPose& pose) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int joint : pose.reference_joints) sum += body.joints.row(joint).transpose();
  return sum / double(pose.reference_joints.size());
}

// The unit horizontal part of a direction; throws when there is (nearly) none.
Eigen::Vector3d horizontal_unit(const Eigen::Vector3d& direction, const std::string& what) {
  const Eigen::Vector3d flat(direction.x(), direction.y(), 0);
  require(flat.norm() > 1e-9, "a placement direction has no horizontal part",
          {.field = what, .value = fmt::format("({:.3f}, {:.3f}, {:.3f})", direction.x(), direction.y(), direction.z()),
           .expected = "a direction with a horizontal component"});
  return flat.normalized();
}

// The vertical shift that sinks the body kPlacementContactDepth into what is under it, by bisection between
// the reference joints 35 cm above and 20 cm below the point (`reference_z`: their height before the shift).
double drop_height(const scene::SdfGrid& sdf, const Eigen::Vector3d& point_world,
                   const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3f& base, double reference_z,
                   const std::string& what) {
  auto lowest_sdf = [&](double dz) { return min_sdf(sdf, vertices, base + Eigen::Vector3f(0, 0, float(dz))); };
  const double target = -kPlacementContactDepth;
  double above = point_world.z() + 0.35 - reference_z, below = point_world.z() - 0.2 - reference_z;
  require(lowest_sdf(above) >= target, "the pose touches geometry 35 cm above its anchor point",
          {.field = what, .value = fmt::format("min SDF {:.4f} m", lowest_sdf(above)),
           .expected = "free space above the anchor point: another point or direction"});
  require(lowest_sdf(below) < target, "nothing supports the pose within 20 cm below its anchor point",
          {.field = what, .expected = "a surface under the anchor point"});
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (above + below);
    (lowest_sdf(mid) >= target ? above : below) = mid;
  }
  return above;
}

}  // namespace

std::pair<double, double> anchor_height_range(PoseAnchor anchor) {
  switch (anchor) {
    case PoseAnchor::seat: return {0.03, 0.30};  // pelvis joint over the seat
    case PoseAnchor::back: return {0.03, 0.30};  // pelvis joint over the mattress or pad
    case PoseAnchor::feet: return {0.00, 0.30};  // ankles over the floor or step
    case PoseAnchor::side: return {0.05, 0.35};  // pelvis joint over the surface, the hip's width up
  }
  return {0, 0};
}

PosedBody pose_body(const body::BodyModel& model, const std::string& pose_name, const Eigen::Matrix3d& orientation,
                    const Eigen::Vector3d& transl) {
  const SyntheticPose& pose = synthetic_pose(pose_name);
  const auto options = model.data().v_template.options();
  const Eigen::AngleAxisd rotation(orientation);
  const Eigen::Vector3d axis_angle = rotation.angle() * rotation.axis();
  PosedBody body;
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

double support_fraction(const scene::SdfGrid& sdf, const std::vector<Eigen::Vector3f>& vertices) {
  if (vertices.empty()) return 0;
  const auto touch = float(kSupportDistance), reach = float(kSupportReach);
  // No surface lies within the SDF value of a point, so stepping down by it less half the touch distance cannot
  // pass a surface unseen; each step is at least that half.
  auto supported = [&](const Eigen::Vector3f& vertex) {
    for (float down = 0; down <= reach;) {
      const float distance = scene::sample(sdf, vertex - Eigen::Vector3f(0, 0, down));
      if (distance <= touch) return true;
      down += distance - 0.5f * touch;
    }
    return false;
  };
  const auto count = std::count_if(vertices.begin(), vertices.end(), supported);
  return double(count) / double(vertices.size());
}

Placement place_pose(const body::BodyModel& model, const std::string& pose_name, const scene::SdfGrid& sdf,
                     const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction_any, double setback,
                     const std::string& what) {
  const SyntheticPose& pose = synthetic_pose(pose_name);
  const Eigen::Vector3d direction = horizontal_unit(direction_any, what);
  const Eigen::Matrix3d orientation = anchor_orientation(pose.anchor, direction);
  const PosedBody unplaced = pose_body(model, pose_name, orientation, Eigen::Vector3d::Zero());
  const Eigen::Vector3d reference = reference_point(unplaced, pose) + setback * direction;
  const Eigen::Vector3f base(float(point_world.x() - reference.x()), float(point_world.y() - reference.y()), 0.f);
  const double dz = drop_height(sdf, point_world, unplaced.vertices, base, reference.z(), what);

  Placement p;
  p.body = pose_body(model, pose_name, orientation, Eigen::Vector3d(base.x(), base.y(), dz));
  p.direction = direction;
  p.metrics = eval::physical_metrics(sdf, p.body.vertices);
  p.anchor_height = reference_point(p.body, pose).z() - point_world.z();
  p.support = support_fraction(sdf, p.body.vertices);
  const auto [lo, hi] = anchor_height_range(pose.anchor);
  require(p.metrics.non_collision >= 0.99 && p.metrics.contact == 1.0 && p.metrics.min_psi >= -kPlacementMaxDepth &&
              p.anchor_height >= lo && p.anchor_height <= hi,
          fmt::format("the pose {} is not contact-correct and penetration-free there", pose_name),
          {.field = what,
           .value = fmt::format("min SDF {:.4f} m, non-collision {:.4f}, reference joints {:.3f} m above the point",
                                p.metrics.min_psi, p.metrics.non_collision, p.anchor_height),
           .expected = fmt::format("non-collision >= 0.99, min SDF in [{}, 0] m, reference joints {}..{} m above",
                                   -kPlacementMaxDepth, lo, hi)});
  return p;
}

std::vector<PlacementTry> try_placement_yaws(const body::BodyModel& model, const std::string& pose_name,
                                             const scene::SdfGrid& sdf, const Eigen::Vector3d& point_world,
                                             const Eigen::Vector3d& direction_hint, double setback,
                                             const std::string& what) {
  const Eigen::Vector3d hint = horizontal_unit(direction_hint, what);
  std::vector<PlacementTry> tries;
  for (double yaw_deg : kPlacementYawsDeg) {
    PlacementTry t;
    t.yaw_from_hint_deg = yaw_deg;
    const Eigen::Vector3d direction = Eigen::AngleAxisd(yaw_deg * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ()) * hint;
    try {
      t.placement = place_pose(model, pose_name, sdf, point_world, direction, setback, what);
      t.placement->yaw_from_hint_deg = yaw_deg;
    } catch (const Error& e) {
      t.failure = e.what();
    }
    tries.push_back(std::move(t));
  }
  return tries;
}

std::vector<Placement> choose_placements(const body::BodyModel& model, const std::string& pose_name,
                                         const scene::SdfGrid& sdf, const Eigen::Vector3d& point_world,
                                         const Eigen::Vector3d& direction_hint, double setback, const std::string& what) {
  std::vector<PlacementTry> tries = try_placement_yaws(model, pose_name, sdf, point_world, direction_hint, setback, what);
  std::vector<Placement> placed;
  for (PlacementTry& t : tries)
    if (t.placement) placed.push_back(std::move(*t.placement));
  require(!placed.empty(), fmt::format("the pose {} fits no direction at the point", pose_name),
          {.field = what, .value = tries.front().failure,
           .expected = "a point with room for the pose on a supporting surface"});
  // Lying, the surface decides the direction (along the bed, not across it); upright, every direction a seat or
  // floor allows is as good, and facing the hint (the cameras) is what a person there would do.
  const PoseAnchor anchor = synthetic_pose(pose_name).anchor;
  const bool lying = anchor == PoseAnchor::back || anchor == PoseAnchor::side;
  std::stable_sort(placed.begin(), placed.end(), [lying](const Placement& a, const Placement& b) {
    const double turn_a = std::abs(a.yaw_from_hint_deg), turn_b = std::abs(b.yaw_from_hint_deg);
    if (lying && a.support != b.support) return a.support > b.support;
    if (turn_a != turn_b) return turn_a < turn_b;
    return a.support > b.support;
  });
  return placed;
}

}  // namespace genzi::lift
