#pragma once
// Hand-built meshes for the ray-index and SDF tests: exact shapes whose distances are known in closed form.
#include <Eigen/Core>

#include "genzi/scene/mesh.h"

namespace genzi::scene::test {

// A square in the z = height plane, [-half, half]^2, wound counter-clockwise seen from +z (normal +z).
TriangleMesh make_quad(float half, float height = 0.f);

// An axis-aligned box with outward (counter-clockwise) faces; 12 triangles. `open_top` leaves out the +z face.
TriangleMesh make_box(const Eigen::Vector3f& min, const Eigen::Vector3f& max, bool open_top = false);

// A UV sphere with outward faces; `rings` latitude bands and `segments` longitude slices.
TriangleMesh make_sphere(const Eigen::Vector3f& center, float radius, int rings, int segments);

// The same triangles wound the other way (normals flipped), as in badly exported Sketchfab models.
TriangleMesh flip_winding(TriangleMesh mesh);

}  // namespace genzi::scene::test
