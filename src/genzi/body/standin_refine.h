#pragma once
// Brings the stand-in's surface up to an exact vertex count (SMPL-X's 10,475) by splitting its longest edges, each
// new vertex projected onto the true surface. The decimated mesh's count depends on the size field; the split
// gives the exact count while keeping the mesh close to uniform (the longest edges go first).
#include <Eigen/Core>
#include <functional>

#include "genzi/body/standin_mesher.h"

namespace genzi::body::standin {

// Splits edges until the mesh has `target_vertices` vertices; every face on a split edge becomes two with the
// same winding (one keeps the face's index, the other is appended), so a closed surface stays closed. Throws
// genzi::Error when the mesh already has more vertices or has no edge left to split.
void split_to_vertex_count(SurfaceMesh& mesh, int target_vertices,
                           const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& project);

}  // namespace genzi::body::standin
