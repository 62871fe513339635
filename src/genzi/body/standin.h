#pragma once
// The stand-in body: a generated, licence-free body model in SMPL-X's npz layout, for machines without the
// (licensed) SMPL-X files. Same 55-joint tree and order, same keys and conventions, its own mesh of a 1.70 m adult
// (docs/standin.md says how it is built) with SMPL-X's 10,475 vertices (a generated ~9.2 k-vertex surface refined
// by edge splits, standin_refine.h), its nose, eyes, ears, toes, heels and fingertips at the SMPL-X vertex ids that smplx reads its
// extra joints from, so the smplx package loads and poses it unchanged. Deterministic: the same build writes the
// same bytes.
//
// Keys (float32 unless noted): v_template (V,3); f (F,3) uint32; shapedirs (V,3,20) = 10 body + 10
// expression (v1.0 layout: smplx reads expression at 10:20); posedirs (V,3,486) all zero; J_regressor
// (55,V); weights (V,55); kintree_table (2,55) int64, parents in row 0 with the uint32 sentinel first;
// hands_componentsl/r (45,45); hands_meanl/r (45); lmk_faces_idx (51) int64; lmk_bary_coords (51,3);
// genzi_standin (1) uint8, the marker (its value is the generator's version); genzi_vertex_joint_ids (21) int64,
// smplx's extra-joint order (equal to kSmplxVertexJointIds).
#include <filesystem>

#include "genzi/core/npy.h"

namespace genzi::body {

// Generates the model's arrays (about a second on two cores).
NpzArchive make_standin_model();

// Generates the model and writes it (atomically) to npz_path, logging that it is a stand-in.
void write_standin_model(const std::filesystem::path& npz_path);

}  // namespace genzi::body
