#pragma once
// Small scene files written by the import tests, so each format's path through Assimp is checked on content whose
// every value is known.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>

#include "genzi/core/image.h"
#include "genzi/scene/mesh.h"

namespace genzi::test {

// RFC 4648 base64, for data URIs.
std::string base64(std::string_view bytes);

// An image encoded as PNG bytes (written to `scratch` and read back).
std::string png_bytes(const Image8& image, const std::filesystem::path& scratch);

void write_text(const std::filesystem::path& path, std::string_view text);

// A 2x2 RGBA texture with four distinct, known texels.
Image8 checker_texture();

// A glTF with everything embedded as data URIs: one triangle (0,0,0) (1,0,0) (0,1,0) with UVs equal to its x,y,
// per-vertex colours red/green/blue (alpha 1), a material "painted" with baseColorFactor (0.5, 0.25, 1, 0.8) and
// checker_texture() as its base colour texture, placed by two nodes: one translated by (1,2,3) and scaled by 2, one
// mirrored in x (scale -1, 1, 1).
std::string embedded_gltf(const std::filesystem::path& scratch);

// An ASCII FBX 7.4 file: a 100 x 100 x 45 box of quads from the origin, with UpAxis 2 (+z) and UnitScaleFactor
// `cm_per_unit`, and a material "Red" with DiffuseColor (1, 0, 0).
std::string ascii_fbx_box(double cm_per_unit);

// Distance from `point` to the nearest triangle of `mesh` (brute force; for test-sized checks).
double distance_to_surface(const scene::TriangleMesh& mesh, const Eigen::Vector3d& point);

}  // namespace genzi::test
