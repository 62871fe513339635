#pragma once
// Renumbers a body model archive's vertices (SMPL-X's npz layout). The stand-in needs it because smplx takes its
// extra joints (nose, eyes, ears, toes, heels, fingertips) from fixed SMPL-X vertex ids (vertex_joints.h), so a
// body that smplx loads unchanged must have those features at those ids.
#include <cstdint>
#include <vector>

#include "genzi/core/npy.h"

namespace genzi::body {

// `order[new_id] = old_id`, a permutation of 0..V-1. Moves the rows of v_template, shapedirs, posedirs and weights
// and the columns of J_regressor, renumbers f and genzi_vertex_joint_ids; faces keep their order, so lmk_faces_idx
// and lmk_bary_coords stay valid. Throws genzi::Error for a missing key or an order that is not a permutation.
NpzArchive reorder_vertices(const NpzArchive& model, const std::vector<std::int64_t>& order);

// The permutation closest to the identity (one swap per vertex moved) that takes vertex `from[k]` to `to[k]`.
// `from` and `to` each hold distinct ids below num_vertices.
std::vector<std::int64_t> order_moving(const std::vector<std::int64_t>& from, const std::vector<std::int64_t>& to,
                                       std::int64_t num_vertices);

}  // namespace genzi::body
