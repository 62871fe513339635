#pragma once
// Ray and closest-point queries over a triangle mesh, on Embree 3. Embree stays behind a pimpl.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include "genzi/scene/mesh.h"

namespace genzi::scene {

struct Ray {
  Eigen::Vector3f origin;
  Eigen::Vector3f direction;  // need not be unit length; t is in units of |direction|
  float tnear = 0.f;
  float tfar = std::numeric_limits<float>::infinity();
};

struct Hit {
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t face = none;  // index into the mesh's faces (offset by geometry, see RayIndex ctor)
  std::uint32_t geometry = none;
  float t = std::numeric_limits<float>::infinity();
  float u = 0.f, v = 0.f;     // barycentrics of vertices 1 and 2 of the face
  Eigen::Vector3f normal{0.f, 0.f, 0.f};  // unnormalised geometric normal (from the winding)
  bool hit() const { return face != none; }
};

struct ClosestPoint {
  std::uint32_t face = Hit::none;
  std::uint32_t geometry = Hit::none;
  float distance = std::numeric_limits<float>::infinity();
  Eigen::Vector3f point{0.f, 0.f, 0.f};
  bool found() const { return face != Hit::none; }
};

class RayIndex {
 public:
  // Each mesh becomes one geometry (geometry id = its position in `meshes`). The meshes must outlive the index.
  explicit RayIndex(std::span<const TriangleMesh* const> meshes);
  explicit RayIndex(const TriangleMesh& mesh);
  ~RayIndex();
  RayIndex(RayIndex&&) noexcept;
  RayIndex& operator=(RayIndex&&) noexcept;

  Hit intersect(const Ray& ray) const;
  bool occluded(const Ray& ray) const;
  // Batched queries; they use Embree's packet/stream paths and run in parallel with TBB.
  void intersect(std::span<const Ray> rays, std::span<Hit> hits) const;
  void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const;

  // Every surface crossing of each ray in [tnear, tfar], sorted by t, a triangle reported once per ray. Coincident
  // triangles (a bed's underside on the floor, a double-sided face) are all reported, which restarting
  // intersect() past each hit cannot do: it skips the second of two triangles at the same t. Parallel with TBB.
  std::vector<std::vector<Hit>> all_hits(std::span<const Ray> rays) const;

  // Closest point on the surface within `radius` (a truncation radius keeps it fast); not found beyond it.
  ClosestPoint closest_point(const Eigen::Vector3f& point, float radius) const;

  const TriangleMesh& mesh(std::uint32_t geometry = 0) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace genzi::scene
