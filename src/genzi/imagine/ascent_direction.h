#pragma once
// The horizontal direction in which the walkable surface around a point rises by about a step: the way up a
// flight of stairs, which a person climbing it faces.

#include <Eigen/Core>
#include <optional>

#include "genzi/scene/ray_index.h"

namespace genzi::imagine {

// Probes the surface height 0.35 m from the point in 16 directions (a ray straight down from 0.6 m above the
// point's height) and returns the direction whose surface is highest, if it is 8-45 cm above the point (one or two
// steps); nullopt on flat ground or where nothing is found.
std::optional<Eigen::Vector3d> ascent_direction(const scene::RayIndex& index, const Eigen::Vector3d& point_world);

}  // namespace genzi::imagine
