#pragma once
// The lifting benchmark's cases: a scene, its SDF around an interaction point, the views the project's view
// selection picks there, and a ground-truth body from the pose library (synthetic_poses.h) placed
// contact-correct and penetration-free.
//
// Placement: the pose is turned by anchor_orientation (SMPL-X's y-up, +z-facing frame to the world's z-up, then
// the yaw of the anchor direction), its reference joints are put over the point horizontally, and the body is
// lowered along -z by bisection until the smallest SDF value over its vertices is kPlacementClearance. The case
// is then checked (non-collision >= 0.99, smallest SDF in [0, 2 cm], the reference joints at a plausible height
// above the point). If the spec's direction fails, the other yaws in 45-degree steps are tried (recorded in the
// case); a case that fits no way is an error in the case, reported as genzi::Error, never skipped.
#include <ATen/core/Tensor.h>
#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/core/config.h"
#include "genzi/eval/physical.h"
#include "genzi/lift/synthetic_observations.h"
#include "genzi/lift/synthetic_poses.h"
#include "genzi/scene/sdf.h"
#include "genzi/views/view_set.h"

namespace genzi::lift {

inline constexpr double kPlacementClearance = 0.002;  // m between the body and the surface it rests on
inline constexpr const char* kBuiltinRoomScene = "builtin:room";

struct SyntheticCaseSpec {
  std::string name;
  std::string prompt;
  std::string scene;            // kBuiltinRoomScene, or a path relative to the scenes folder
  std::string pose;             // a synthetic_poses() name
  Eigen::Vector3d point_file;   // interaction point, the scene file's coordinates and units
  Eigen::Vector3d direction_file;  // facing (seat, feet) or head direction (back), in the file's axes
  std::string decoy_pose;       // the library pose an "other pose" outlier view shows
  // How far behind the point (against the direction, metres) the reference joints go: on a stair tread the
  // supporting ankle sits back so that the toes clear the next riser.
  double setback = 0;
};

// Every case of the benchmark, built-in room first.
const std::vector<SyntheticCaseSpec>& synthetic_case_specs();
// The specs whose name contains any of the filters (all when the list is empty); throws genzi::Error naming
// the filter that matches nothing.
std::vector<SyntheticCaseSpec> select_case_specs(const std::vector<std::string>& filters);

// The ground-truth body in SMPL-X's parameters (betas and hands at zero, expression neutral).
struct GroundTruthBody {
  std::string pose;
  Eigen::Matrix3d orientation = Eigen::Matrix3d::Identity();  // global rotation (about the rest pelvis)
  Eigen::Vector3d transl = Eigen::Vector3d::Zero();
  std::vector<double> body_pose;                              // 63 axis-angle
  std::vector<Eigen::Vector3f> vertices;
  Eigen::Matrix<double, Eigen::Dynamic, 3> joints;            // the 127 output joints
  FitJoints fit_joints{};                                     // joints at fit_target_joints()
};

struct SyntheticCase {
  SyntheticCaseSpec spec;
  std::string scene_path;   // what was loaded ("builtin:room" for the built-in room)
  std::string unit;         // what load_scene chose, with its reason
  double metres_per_unit = 1;
  std::string unit_reason;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  scene::SdfGrid sdf;
  std::vector<views::View> views;
  GroundTruthBody truth;
  FitJoints decoy_joints{};          // the decoy pose, same orientation and translation
  eval::PhysicalMetrics placement;   // of the ground truth
  double anchor_height = 0;          // reference joints' mean height above the point (m)
  Eigen::Vector3d direction_world = Eigen::Vector3d::UnitX();  // the facing / head direction used
  double yaw_from_spec_deg = 0;      // how far it is turned from the spec's (0 unless that way did not fit)
};

// The body of `pose_name` turned by `orientation`, shifted by `transl` (betas zero, default hands), on the
// model's device and dtype.
GroundTruthBody pose_body(const body::BodyModel& model, const std::string& pose_name, const Eigen::Matrix3d& orientation,
                          const Eigen::Vector3d& transl);

// Loads the scene (config scene.unit / scene.up), builds the SDF (sdf.*), selects the views (views.*) and places
// the ground truth. Scene files are found under scenes_dir. Throws genzi::Error for a missing scene and for a
// ground truth that fails the placement checks.
SyntheticCase build_case(const SyntheticCaseSpec& spec, const body::BodyModel& model, const Config& config,
                         const std::filesystem::path& scenes_dir);

}  // namespace genzi::lift
