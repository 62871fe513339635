#pragma once
// Putting a library pose (synthetic_poses.h) onto a scene, contact-correct and penetration-free: the lifting
// benchmark's ground truth (synthetic_cases.h) and template mode's hypotheses (imagine/template_source.h) are
// placed by the same code.
//
// One placement: the pose is turned by anchor_orientation(anchor, direction), its reference joints go over the
// point horizontally (moved `setback` metres against the direction), and the body is lowered along -z by bisection
// from 35 cm above the point until the smallest SDF value over its vertices is -kPlacementContactDepth. It is then
// checked: non-collision >= 0.99, smallest SDF in [-2 mm, 0] (in contact by spec §8.3, which counts psi <= 0, and
// no deeper than the SDF's own error), the reference joints at the anchor's plausible height
// above the point (anchor_height_range: seat and back 3-30 cm, feet 0-30 cm, side 5-35 cm).
//
// try_placement_yaws places at every yaw of kPlacementYawsDeg around the direction hint, in that order (the
// benchmark keeps the first that passes). choose_placements keeps the ones that pass. Lying poses (back, side)
// are ordered by support (the fraction of vertices that touch a surface or have one right below them: a body
// lying along a bed is held up all along while one lying across it hangs over the edges), then by how little
// they turn from the hint; upright poses (seat, feet) by how little they turn from the hint (the cameras: a
// person faces the room), then by support.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/eval/physical.h"
#include "genzi/lift/synthetic_observations.h"
#include "genzi/lift/synthetic_poses.h"
#include "genzi/scene/sdf.h"

namespace genzi::lift {

// m the lowest vertex sinks into the surface the body rests on: a body placed exactly at psi = 0 could come out a
// rounding above it, and spec §8.3 would count it as floating.
inline constexpr double kPlacementContactDepth = 0.0005;
inline constexpr double kPlacementMaxDepth = 0.002;  // m: a placed body deeper than this penetrates
inline constexpr double kSupportDistance = 0.03;      // m: a vertex this close to a surface touches it
inline constexpr double kSupportReach = 0.35;         // m: ... or one this far below it (a lying body's thickness)
// Degrees about +z from the direction hint: the hint first, then the nearest turns, left before right.
inline constexpr std::array<double, 8> kPlacementYawsDeg = {0, 45, -45, 90, -90, 135, -135, 180};

// The plausible height (m) of a pose's reference joints above the anchor point, [low, high].
std::pair<double, double> anchor_height_range(PoseAnchor anchor);

// The body of a library pose turned by `orientation` (about the rest pelvis), shifted by `transl`; betas zero,
// default hands, on the model's device and dtype.
struct PosedBody {
  std::string pose;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();
  std::vector<double> body_pose;                    // 63 axis-angle
  std::vector<Eigen::Vector3f> vertices;
  Eigen::Matrix<double, Eigen::Dynamic, 3> joints;  // the 127 output joints
  FitJoints fit_joints{};                           // joints at fit_target_joints()
};
PosedBody pose_body(const body::BodyModel& model, const std::string& pose_name, const Eigen::Matrix3d& orientation,
                    const Eigen::Vector3d& transl);

struct Placement {
  PosedBody body;
  // Unit, horizontal: the facing (seat, feet) or head direction (back, side) used.
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double yaw_from_hint_deg = 0;
  eval::PhysicalMetrics metrics;
  double anchor_height = 0;  // reference joints' mean height above the point (m)
  double support = 0;        // support_fraction of the body
};

// The fraction of `vertices` that are supported: within kSupportDistance of a surface at the vertex or anywhere
// up to kSupportReach straight below it (-z), found by sphere tracing the SDF downwards.
double support_fraction(const scene::SdfGrid& sdf, const std::vector<Eigen::Vector3f>& vertices);

// One placement along `direction` (horizontal part used; yaw_from_hint_deg = 0). Throws genzi::Error (field
// `what`, e.g. the case or template name) when the direction has no horizontal part, the pose touches geometry
// 35 cm above the point, nothing supports it within 20 cm below, or the checks above fail; the message says which.
Placement place_pose(const body::BodyModel& model, const std::string& pose_name, const scene::SdfGrid& sdf,
                     const Eigen::Vector3d& point_world, const Eigen::Vector3d& direction, double setback,
                     const std::string& what);

// One try per yaw of kPlacementYawsDeg, in that order: the placement, or the message of why that yaw failed.
struct PlacementTry {
  double yaw_from_hint_deg = 0;
  std::optional<Placement> placement;
  std::string failure;  // genzi::Error::what() when placement is empty
};
// Throws genzi::Error (field `what`) only when the hint has no horizontal part.
std::vector<PlacementTry> try_placement_yaws(const body::BodyModel& model, const std::string& pose_name,
                                             const scene::SdfGrid& sdf, const Eigen::Vector3d& point_world,
                                             const Eigen::Vector3d& direction_hint, double setback,
                                             const std::string& what);

// Every yaw that places; best first (see above). Throws genzi::Error (field `what`) with the first yaw's failure
// when none places.
std::vector<Placement> choose_placements(const body::BodyModel& model, const std::string& pose_name,
                                         const scene::SdfGrid& sdf, const Eigen::Vector3d& point_world,
                                         const Eigen::Vector3d& direction_hint, double setback, const std::string& what);

}  // namespace genzi::lift
