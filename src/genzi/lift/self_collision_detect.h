#pragma once
// Broad and narrow phase of body self-collision, free of torch: a grid over the triangles' bounding boxes
// (box_pairs.h) proposes pairs, the separating-axis test (triangle_intersection.h) confirms them.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "genzi/lift/box_pairs.h"

namespace genzi::lift {

struct TriangleCollisions {
  std::vector<std::pair<int64_t, int64_t>> pairs;  // (smaller, larger) face index, sorted, at most `capacity`
  int64_t candidates = 0;  // pairs of different faces whose boxes overlap (each tested exactly)
  int64_t dropped = 0;     // intersecting pairs beyond `capacity`, counted, not kept
};

// Optional filter on confirmed pairs (face a < face b): true keeps the pair. Called concurrently from
// TBB's threads, so it must only read shared state.
using CollisionFilter = std::function<bool(int64_t a, int64_t b)>;

// Every pair of faces that intersect, except pairs sharing a vertex (coordinate equality) and pairs the
// filter rejects. Faces must index into vertices (checked: genzi::Error otherwise). When more than
// `capacity` pairs intersect, the smallest `capacity` in (a, b) order are kept, so the result does not depend
// on the thread schedule.
TriangleCollisions find_intersecting_triangles(std::span<const Eigen::Vector3d> vertices,
                                               std::span<const std::array<int64_t, 3>> faces, int64_t capacity,
                                               const CollisionFilter& filter = {});

// The same search repeated on one mesh whose vertices move a little between calls (a fit's steps). Candidate
// pairs (boxes overlapping once inflated by `margin`, no vertex index in common) come from the grid and are
// reused while every vertex, after the best rigid alignment onto the mesh they were found on, stays within
// `margin` of its position then: two triangles intersecting now had boxes within that distance. Each call
// still tests every candidate with the current boxes and the exact test, so it finds exactly the pairs
// find_intersecting_triangles finds; `candidates` counts the box-overlapping candidates.
// When the body moves faster than the margin (a fit's hands move millimetres a step), candidates found with
// inflated boxes are thrown away unused, and such a search costs more than an exact one. So after a candidate set
// that was never reused, calls that cannot reuse search exactly (find_intersecting_triangles), leaving that
// candidate set and its reference mesh as they are, until kExactSearchesBeforeRetry of them in a row; then
// candidates are searched for again.
class IntersectingTriangleTracker {
 public:
  static constexpr int64_t kExactSearchesBeforeRetry = 8;

  IntersectingTriangleTracker(std::vector<std::array<int64_t, 3>> faces, double margin);
  TriangleCollisions find(std::span<const Eigen::Vector3d> vertices, int64_t capacity,
                          const CollisionFilter& filter = {});
  int64_t rebuilds() const { return rebuilds_; }  // candidate sets searched for (inflated boxes)
  int64_t exact_searches() const { return exact_searches_; }  // calls answered by an exact search instead
  std::size_t cached_candidates() const { return candidates_.size(); }

 private:
  std::vector<std::array<int64_t, 3>> faces_;
  std::vector<BoxIds> ids_;  // faces_ for the box search
  double margin_;
  Eigen::Matrix3Xd reference_;  // the vertices the candidates were found on
  std::vector<std::pair<int64_t, int64_t>> candidates_;
  int64_t rebuilds_ = 0;
  int64_t exact_searches_ = 0;
  bool reused_ = false;       // whether a call was served by the current candidates
  int64_t exact_streak_ = 0;  // exact searches since the last candidate search
};

}  // namespace genzi::lift
