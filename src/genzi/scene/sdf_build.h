#pragma once
// Builds a signed distance field over a local box around a point, from the scene's RayIndex (CPU: Embree + TBB).
//
// Unsigned distance, and its accuracy:
//   * Band: every node within `band_voxels` (3) node spacings of the surface gets its exact distance from an
//     Embree closest-point query truncated at that radius (8^3-node bricks with no surface near them are skipped
//     with one query each). Exact to float precision.
//   * Far field, coarse to fine: unbounded exact queries at every 16th node; propagation over every 4th node
//     bounds the exact queries there; then two rounds of closest-triangle propagation over all nodes (each node
//     is offered its neighbours' triangles along +-x, +-y, +-z sweeps, with diagonal neighbours on the x sweep,
//     and keeps the nearest by exact point-triangle distance). Every far value is therefore the distance to a
//     real triangle: never below the true distance, exact at the seed nodes and for flat surfaces, and in the
//     tests within 0.1 voxel of the analytic distance (worst near a sphere's centre, where every direction is
//     nearly closest; sdf_test.cpp checks it). Surfaces outside the box count: the queries search the whole scene.
// Sign: InsideTest's vote (inside_test.h) evaluated on whole grid lines at once, at node + a fixed jitter of
//   0.01-0.03% of a voxel (so lines never run exactly along axis-aligned faces or edges through nodes). A node is
//   negative exactly when InsideTest (with the same reach, and winding for SignMethod::rays only) says the
//   jittered point is inside.
// Cost (bench/scene, 1 M triangles, 201 x 201 x 151 nodes): about 6 s of CPU in all, spread over the cores by
//   TBB; memory 12 bytes per node while building (distance + triangle id) plus a copy of the triangles' corners.
#include <Eigen/Core>
#include <string_view>

#include "genzi/scene/inside_test.h"
#include "genzi/scene/ray_index.h"
#include "genzi/scene/sdf.h"

namespace genzi::scene {

enum class SignMethod {
  rays,    // the per-piece ray vote of inside_test.h, parity and winding: negative inside solids
  parity,  // the same vote on parity alone (for exports whose room walls face outward, see inside_test.h)
  none,    // unsigned distance everywhere (diagnostics, or scenes whose solids the vote cannot see)
};
// "rays" | "parity" | "none" (config key sdf.sign); throws genzi::Error naming the key otherwise.
SignMethod parse_sign_method(std::string_view text);

// Node spacing is exactly voxel_size: dim = round(box_size / voxel_size) + 1 per axis, and the box is centred on
// `center` (so max - min = (dim - 1) * voxel_size, which may differ from box_size by up to half a voxel).
// Throws genzi::Error on non-positive sizes, more than 256 M nodes, or a scene with no triangles.
SdfGrid build_sdf(const RayIndex& index, const Eigen::Vector3d& center, const Eigen::Vector3d& box_size,
                  double voxel_size, SignMethod sign = SignMethod::rays, float sign_reach = default_sign_reach);

}  // namespace genzi::scene
