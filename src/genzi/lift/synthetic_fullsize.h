#pragma once
// An "SMPL-X-sized" synthetic body model for speed measurements: the stand-in (body/standin.h, about 9.2 k
// vertices) refined by splitting its longest edges until it has exactly SMPL-X's 10,475 vertices, so the
// per-vertex work of a fit (skinning, SDF sampling, self-penetration) costs what it would with the real model.
// It is not SMPL-X: same skeleton, shape space and behaviour as the stand-in, just a finer mesh. Its face count
// follows from the splits (a closed surface: 2 V - 4 = 20,946), a little above SMPL-X's 20,908.
//
// How the arrays follow the splits: each split appends one vertex at the edge's midpoint, so every existing
// vertex id (the extra-joint ids, genzi_vertex_joint_ids) is unchanged; every per-vertex array (v_template,
// shapedirs, posedirs, weights) is interpolated at the midpoint, the skinning rows renormalised to sum to 1;
// J_regressor gets zero columns for the new vertices, so the joints are exactly the stand-in's for every shape.
// Each face on the edge (both neighbours) is split in two, keeping its winding: one half keeps the face's index
// and the other is appended. Landmark faces (lmk_faces_idx) are never split, so the landmarks and their
// barycentric coordinates stay valid.
#include <cstdint>

#include "genzi/core/npy.h"

namespace genzi::lift {

inline constexpr std::int64_t kSmplxVertexCount = 10475;

// Refines a model archive in the stand-in / SMPL-X npz layout to `target_vertices`. Throws genzi::Error when the
// archive lacks a needed key, already has more vertices, or runs out of splittable edges.
NpzArchive refine_to_vertex_count(const NpzArchive& model, std::int64_t target_vertices);

// make_standin_model() refined to kSmplxVertexCount vertices (deterministic).
NpzArchive make_fullsize_synthetic_model();

}  // namespace genzi::lift
