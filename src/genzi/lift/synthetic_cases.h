#pragma once
// The lifting benchmark's cases: a scene, its SDF around an interaction point, the views the project's view
// selection picks there, and a ground-truth body from the pose library (synthetic_poses.h) placed
// contact-correct and penetration-free.
//
// Placement (placement.h): the spec's direction first; if the body does not fit that way, the other yaws of
// kPlacementYawsDeg, in that order, and the first that passes is kept (its turn is recorded in the case); a case
// that fits no way is an error in the case, reported as genzi::Error, never skipped.
#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/core/config.h"
#include "genzi/lift/placement.h"
#include "genzi/lift/synthetic_observations.h"
#include "genzi/scene/sdf.h"
#include "genzi/views/view_set.h"

namespace genzi::lift {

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

struct SyntheticCase {
  SyntheticCaseSpec spec;
  std::string unit;         // what load_scene chose, with its reason
  double metres_per_unit = 1;
  std::string unit_reason;
  Eigen::Vector3d point_world = Eigen::Vector3d::Zero();
  scene::SdfGrid sdf;
  std::vector<views::View> views;
  // The ground truth (SMPL-X parameters: betas and hands at zero, expression neutral) and its checks; its
  // yaw_from_hint_deg is how far it is turned from the spec's direction (0 unless that way did not fit).
  Placement truth;
  FitJoints decoy_joints{};  // the decoy pose, same orientation and translation
};

// Loads the scene (config scene.unit / scene.up), builds the SDF (sdf.*), selects the views (views.*) and places
// the ground truth. Scene files are found under scenes_dir. Throws genzi::Error for a missing scene and for a
// ground truth that fails the placement checks.
SyntheticCase build_case(const SyntheticCaseSpec& spec, const body::BodyModel& model, const Config& config,
                         const std::filesystem::path& scenes_dir);

}  // namespace genzi::lift
