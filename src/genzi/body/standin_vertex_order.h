#pragma once
// Renumbers the stand-in's mesh. smplx takes its extra joints (nose, eyes, ears, toes, heels, fingertips) from fixed
// SMPL-X vertex ids (vertex_joints.h), so a body that smplx loads unchanged must have those features at those ids;
// the generator renumbers the mesh before it computes anything per vertex.
#include <vector>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

// The permutation closest to the identity (one swap per vertex moved) that takes vertex `from[k]` to `to[k]`, as
// order[new_id] = old_id. `from` and `to` each hold distinct ids below num_vertices; throws genzi::Error otherwise.
std::vector<int> order_moving(const std::vector<int>& from, const std::vector<int>& to, int num_vertices);

// New vertex v is old vertex order[v]; faces keep their order and winding (their corners renumbered).
void reorder_vertices(SurfaceMesh& mesh, const std::vector<int>& order);

// values[order[v]] for each v: a per-vertex array in the new order.
std::vector<int> reordered(const std::vector<int>& values, const std::vector<int>& order);

}  // namespace genzi::body::standin
