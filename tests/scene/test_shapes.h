#pragma once
// Hand-built meshes for the ray-index and SDF tests: exact shapes whose distances are known in closed form.
#include <Eigen/Core>

#include "genzi/scene/mesh.h"

namespace genzi::scene::test {

// A square in the z = height plane, [-half, half]^2, wound counter-clockwise seen from +z (normal +z).
TriangleMesh make_quad(float half, float height = 0.f);

// An axis-aligned box with outward (counter-clockwise) faces; 12 triangles. `open_top` leaves out the +z face.
TriangleMesh make_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max, bool open_top = false);

// Stairs as treads and risers only, as scene exports build them: no sides, no underside, no back. Step k's
// riser is the plane y = k * depth for z in [k * rise, (k + 1) * rise] (facing -y), its tread the plane
// z = (k + 1) * rise for y in [k * depth, (k + 1) * depth] (facing +z); x spans [0, width]. One welded piece.
TriangleMesh make_open_stairs(int steps, float width, float depth, float rise);

// A UV sphere with outward faces; `rings` latitude bands and `segments` longitude slices.
TriangleMesh make_sphere(const Eigen::Vector3f& center, float radius, int rings, int segments);

// The same triangles wound the other way (normals flipped), as in badly exported Sketchfab models.
TriangleMesh flip_winding(TriangleMesh mesh);

}  // namespace genzi::scene::test
