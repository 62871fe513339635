#pragma once
// Internal to the inside test and the SDF sign (not for other modules): surface crossings along axis-aligned
// lines, labelled by the connected surface piece they belong to, and the vote that turns them into inside/outside.
// The reasoning behind the vote is at the top of inside_test.h.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "genzi/scene/ray_index.h"

namespace genzi::scene::detail {

// Crossings of one surface piece closer than this along a line count once: a ray through a shared edge hits both
// triangles, and double-sided exports duplicate every face with the opposite winding.
inline constexpr float crossing_merge_distance = 1e-4f;  // metres

struct Crossing {
  float t;                  // distance along the line from its origin (metres)
  std::uint32_t component;  // global surface-piece id
  // The crossed face's winding seen along the line: +1 its front faces the way the line runs (the line leaves
  // through it), -1 against it (enters), 0 edge-on or coincident faces of both windings (double-sided exports).
  std::int8_t facing;
};

// Labels every triangle with its connected surface piece: triangles sharing a vertex position (welded at
// 1e-5 m, since exporters split vertices at UV and normal seams) belong to the same piece. Geometries are
// labelled when first asked for, so pieces that no line ever meets cost nothing. Not thread-safe.
class ComponentMap {
 public:
  explicit ComponentMap(const RayIndex& index) : index_(&index) {}
  std::uint32_t component(std::uint32_t geometry, std::uint32_t face);

 private:
  const RayIndex* index_;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> face_component_;  // geometry -> per face
  std::uint32_t next_component_ = 0;
};

// Crossings of many lines, stored flat: line i owns crossings[offsets[i], offsets[i + 1]), sorted by t.
struct LineCrossings {
  std::vector<std::size_t> offsets{0};
  std::vector<Crossing> crossings;
  std::span<const Crossing> line(std::size_t i) const {
    return {crossings.data() + offsets[i], crossings.data() + offsets[i + 1]};
  }
  std::size_t num_lines() const { return offsets.size() - 1; }
};

// Every surface crossing along each segment origin + t * direction, t in [0, tfar] (direction of unit length),
// coincident triangles included (RayIndex::all_hits). `on_progress` (optional) is told how many lines are traced
// after each chunk of lines.
LineCrossings trace_lines(const RayIndex& index, ComponentMap& components, std::span<const Ray> lines,
                          void (*on_progress)(void* user, std::size_t traced) = nullptr, void* user = nullptr);

// The inside vote for a point at position s[a] along line a (a = x, y, z; each line parallel to that axis):
// per surface piece, each half-line (s - reach, s) and (s, s + reach) that it crosses an odd number of times
// is a vote. The point is inside when some piece gets at least 4 of the 6 votes, or (with `winding`) when at
// least 2 of a piece's votes leave through the front of its nearest crossing and more of them do so than enter
// through one (see inside_test.h for why).
bool inside_vote(const std::array<std::span<const Crossing>, 3>& lines, const std::array<float, 3>& s, float reach,
                 bool winding = true);

}  // namespace genzi::scene::detail
