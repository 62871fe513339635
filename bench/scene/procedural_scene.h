#pragma once
// A furnished room built from code, for benchmarks: about `target_triangles` triangles (room shell tessellated
// at 5 cm, then tessellated spheres and boxes standing on the floor until the budget is used), deterministic.
#include <cstddef>

#include "genzi/scene/mesh.h"

namespace genzi::bench {

// The room spans [0, 8] x [0, 6] x [0, 3] metres.
scene::TriangleMesh make_furnished_room(std::size_t target_triangles);

}  // namespace genzi::bench
