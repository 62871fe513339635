#pragma once
// Is a point inside solid geometry? The one sign decision of genzi: the SDF uses it for every voxel and the
// views use it to reject an interaction point buried in a solid.
//
// Method: local ray voting per surface piece.
//   From the point, the six half-lines +-x, +-y, +-z of length `reach` are traced with Embree. For every
//   connected surface piece (triangles sharing welded vertex positions), each half-line that crosses that
//   piece an odd number of times is one vote. The point is inside when some piece collects at least 4 of 6
//   (parity, blind to the winding), or when at least 2 of a piece's votes leave it through the front face of
//   the crossing nearest to the point and more votes leave than enter (winding).
// Why parity first, and not a generalised winding number (GWN):
//   * Scene meshes (Sketchfab) mix outward and inward windings, often within one model; the GWN follows the
//     winding, so a flipped object reads as empty (|w| fixes whole-object flips, not mixed ones, and makes two
//     overlapping objects with opposite windings cancel). Parity ignores the winding entirely.
//   * Voting over six directions tolerates holes: a box with one face missing still gets 5 of 6 votes.
//   * Counting per surface piece keeps overlapping objects solid: parity over the union would read the
//     overlap of two solids as empty (two crossings).
//   * The half-lines stop after `reach` (1 m by default). A room is a closed or nearly closed shell seen from
//     inside; unbounded parity would call the whole room solid. With a bounded reach, room air gets at most 3
//     votes (two walls and the floor or ceiling) as long as the room is wider and taller than 2 * reach, while
//     furniture up to about 2 * reach across in two of its three axes stays solid.
// Why the winding rule as well: solids built as open surfaces get too few parity votes. Stairs modelled as
//   treads and risers only (no sides, no underside; the shared temple's), a platform or a slab larger than
//   2 * reach: below a tread only the tread above and the riser ahead are crossed, 2 votes. Both are left
//   through their front faces, which face away from the solid in any export that renders with back-face
//   culling, while room walls face into the room, so room air is entered, never left. The rule only counts
//   half-lines that cross the piece an odd number of times, so a flipped small object (crossed twice) adds
//   nothing outside it, and double-sided faces (both windings at one place) give no winding at all.
//   Its stated failure: surfaces wound the wrong way read as solid on the side their front faces point to,
//   wherever two half-lines from a point meet them within `reach`: a room exported with its walls facing
//   outward near its corners and floor, flipped stairs above their treads, a flipped object larger than
//   `reach` near its edges. `sdf.sign: parity` (the SDF, and the views' buried-point check) leaves the winding
//   rule out for such files.
// Cost: whole grid lines are classified at once; one traced line serves every voxel on it, which makes the sign
//   of a 6 M-voxel grid cost about one ray per voxel row (see sdf_build.cpp).
// Every crossing counts, coincident faces of different pieces included (a bed's underside on the floor: both
// pieces are crossed there; RayIndex::all_hits). Crossings of one piece closer than 0.1 mm count once (shared
// edges, duplicated double-sided faces).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>

#include "genzi/scene/ray_index.h"

namespace genzi::scene {

inline constexpr float default_sign_reach = 1.0f;  // metres

class InsideTest {
 public:
  // `index` must outlive the test. Surface pieces are labelled lazily, on first contact. `winding` false: the
  // parity vote alone (sdf.sign: parity).
  explicit InsideTest(const RayIndex& index, float reach = default_sign_reach, bool winding = true);
  ~InsideTest();
  InsideTest(InsideTest&&) noexcept;
  InsideTest& operator=(InsideTest&&) noexcept;

  bool inside(const Eigen::Vector3f& point) const;
  // Batched: the three lines through every point traced at once. Calls are serialised internally.
  void inside(std::span<const Eigen::Vector3f> points, std::span<std::uint8_t> inside) const;
  float reach() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One point. It labels the surface pieces of every geometry its lines meet (linear in their triangles) on each
// call; for many points keep an InsideTest.
bool is_inside(const RayIndex& index, const Eigen::Vector3f& point, float reach = default_sign_reach,
               bool winding = true);

}  // namespace genzi::scene
