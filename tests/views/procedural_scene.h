#pragma once
// Procedurally built rooms for the views and render tests and benchmarks, made with scene::SceneBuilder.
#include <Eigen/Core>
#include <cstddef>

#include "genzi/scene/mesh.h"
#include "genzi/scene/scene_builder.h"

namespace genzi::test {

// A 6 x 5 x 3 m room with a table (top at 0.75 m), a stool (seat at 0.45 m) and a shelf against a wall.
scene::Scene make_room();
inline const Eigen::Vector3d room_stool_seat{1.0, -0.8, 0.45};  // on the stool's seat, the interaction point

// A room filled with spheres, about `triangles` faces in all (for the speed benchmarks).
scene::Scene make_dense_room(std::size_t triangles);

}  // namespace genzi::test
