#pragma once
// A small furnished room shipped with genzi, so demos and the lifting benchmark run without third-party scenes.
//
// World frame: metres, +z up, floor top at z = 0; the room spans x in [-3, 3], y in [-2.5, 2.5], walls 2.6 m
// high, no ceiling (cameras above the walls see in). Furniture: a bench, a chair with a backrest, a bed with a
// headboard, a table and a four-step staircase up to a landing, at least 0.8 m apart.
//
// Every piece of furniture and every floor tile is a closed box-like solid with outward faces, and no two solids
// share a vertex position (inside_test.h welds touching vertices into one surface piece, which would make the
// faces where two solids touch count as a crossing). So the SDF sign (sdf_build.h, ray-parity with a 1 m
// reach) reads furniture and the floor (1 m tiles, 0.1 m thick) as solid. The walls are single inward-facing
// quads, not solids: behind them the SDF is the unsigned distance.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "genzi/scene/mesh.h"

namespace genzi::scene {

// A place where a person can sit, lie or stand.
struct RoomAnchor {
  std::string name;
  Eigen::Vector3d point;   // on the surface, world frame
  Eigen::Vector3d facing;  // unit, horizontal: the direction a person using it faces
  std::string surface;     // "seat", "bed", "floor" or "step"
  double height = 0.0;     // z of the surface at `point`
};

// The same mesh on every call (deterministic).
Scene make_builtin_room();

// bench_seat, chair_seat, bed_top, stairs_step1..4 (tread centres), floor_free, landing.
const std::vector<RoomAnchor>& builtin_room_anchors();

}  // namespace genzi::scene
