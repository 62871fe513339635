// The grid broad phase (box_pairs.h) proposes box-overlapping pairs and confirms each exactly on TBB's threads.
#include "genzi/lift/self_collision_detect.h"

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "genzi/core/error.h"
#include "genzi/lift/box_pairs.h"
#include "genzi/lift/triangle_intersection.h"

namespace genzi::lift {
namespace {

// Float boxes that contain the double triangles: rounding outwards keeps every true overlap a candidate.
// Coordinates beyond float's range are clamped to it (a cast would be undefined), so such triangles still meet
// each other there and the exact test in double decides; NaN stays NaN, an empty box.
float float_below(double v) {
  constexpr double kMax = std::numeric_limits<float>::max();
  const float f = static_cast<float>(std::clamp(v, -kMax, kMax));
  return std::max(std::nextafter(f, -std::numeric_limits<float>::infinity()), -std::numeric_limits<float>::max());
}

float float_above(double v) { return -float_below(-v); }

Box bounding_box(const Triangle& t, double inflate) {
  Box box;
  for (int k = 0; k < 3; ++k) {
    box.lower[k] = float_below(std::min({t[0][k], t[1][k], t[2][k]}) - inflate);
    box.upper[k] = float_above(std::max({t[0][k], t[1][k], t[2][k]}) + inflate);
  }
  return box;
}

std::vector<Box> bounding_boxes(std::span<const Triangle> triangles, double inflate) {
  std::vector<Box> boxes(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) boxes[f] = bounding_box(triangles[f], inflate);
  return boxes;
}

std::vector<Triangle> gather_triangles(std::span<const Eigen::Vector3d> vertices,
                                       std::span<const std::array<int64_t, 3>> faces) {
  std::vector<Triangle> triangles(faces.size());
  const auto num_vertices = static_cast<int64_t>(vertices.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int64_t v = faces[f][static_cast<std::size_t>(k)];
      // Checked before building the error's strings: this loop runs for every face at every fit step.
      if (v < 0 || v >= num_vertices) {
        throw Error("face refers to a vertex that does not exist",
                    {.field = "faces[" + std::to_string(f) + "]", .value = std::to_string(v),
                     .expected = "0 <= index < " + std::to_string(num_vertices)});
      }
      triangles[f][static_cast<std::size_t>(k)] = vertices[static_cast<std::size_t>(v)];
    }
  }
  return triangles;
}

void keep_capacity(TriangleCollisions& result, int64_t capacity) {
  const auto total = static_cast<int64_t>(result.pairs.size());
  if (total > capacity) {
    result.dropped = total - capacity;
    result.pairs.resize(static_cast<std::size_t>(capacity));
  }
}

void require_capacity(int64_t capacity) {
  require(capacity >= 0, "the collision buffer cannot be negative",
          {.field = "capacity", .value = std::to_string(capacity), .expected = ">= 0"});
}

// The faces' vertex indices as the box search's ids (gather_triangles has checked them against the vertices).
std::vector<BoxIds> vertex_ids(std::span<const std::array<int64_t, 3>> faces) {
  std::vector<BoxIds> ids(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::size_t k = 0; k < 3; ++k) ids[f][k] = static_cast<int32_t>(faces[f][k]);
  return ids;
}

// Faces that share a vertex index always share that vertex's coordinates: never a collision, and nearly all of
// the box-overlapping pairs, so the box search settles them by their ids. `candidates` counts the box-overlapping
// pairs, or with `distinct_only` those that share no vertex index (what the tracker's candidates hold).
TriangleCollisions search_exactly(std::span<const Triangle> triangles, std::span<const BoxIds> ids, int64_t capacity,
                                  const CollisionFilter& filter, bool distinct_only) {
  const std::vector<Box> boxes = bounding_boxes(triangles, 0.0);
  const BoxPairTest keep = [&](int64_t a, int64_t b) {
    const Triangle& ta = triangles[static_cast<std::size_t>(a)];
    const Triangle& tb = triangles[static_cast<std::size_t>(b)];
    if (triangles_share_vertex(ta, tb) || !triangles_intersect(ta, tb)) return false;
    return !filter || filter(a, b);
  };
  BoxPairs found = overlapping_box_pairs(boxes, keep, ids);
  TriangleCollisions result;
  result.pairs = std::move(found.pairs);
  result.candidates = distinct_only ? found.overlapping - found.sharing_ids : found.overlapping;
  keep_capacity(result, capacity);
  return result;
}

}  // namespace

TriangleCollisions find_intersecting_triangles(std::span<const Eigen::Vector3d> vertices,
                                               std::span<const std::array<int64_t, 3>> faces, int64_t capacity,
                                               const CollisionFilter& filter) {
  require_capacity(capacity);
  const std::vector<Triangle> triangles = gather_triangles(vertices, faces);
  return search_exactly(triangles, vertex_ids(faces), capacity, filter, false);
}

IntersectingTriangleTracker::IntersectingTriangleTracker(std::vector<std::array<int64_t, 3>> faces, double margin)
    : faces_(std::move(faces)), ids_(vertex_ids(faces_)), margin_(margin) {
  require(margin > 0 && std::isfinite(margin), "the collision tracker's margin must be positive",
          {.field = "margin", .value = std::to_string(margin), .expected = "> 0 (metres)"});
}

TriangleCollisions IntersectingTriangleTracker::find(std::span<const Eigen::Vector3d> vertices, int64_t capacity,
                                                     const CollisionFilter& filter) {
  require_capacity(capacity);
  const std::vector<Triangle> triangles = gather_triangles(vertices, faces_);
  const auto n = static_cast<Eigen::Index>(vertices.size());
  const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> current(vertices.data()->data(), 3, n);

  // Intersections are invariant under rigid motion, so the cached candidates stay valid while every vertex,
  // after the best rigid alignment onto the cached mesh, is within the margin of its cached position.
  bool valid = reference_.cols() == n && n > 0;
  if (valid) {
    const Eigen::Matrix4d align = Eigen::umeyama(current, reference_, false);
    const Eigen::Matrix3Xd aligned = (align.topLeftCorner<3, 3>() * current).colwise() + align.topRightCorner<3, 1>();
    valid = (aligned - reference_).colwise().norm().maxCoeff() <= margin_;
  }
  if (valid) {
    reused_ = true;
  } else if (reference_.cols() == n && !reused_ && exact_streak_ < kExactSearchesBeforeRetry) {
    // The last candidates were never reused: the body moves faster than the margin, and an exact search is
    // cheaper than a search with inflated boxes whose candidates would be thrown away again. Same pairs.
    ++exact_searches_;
    ++exact_streak_;
    return search_exactly(triangles, ids_, capacity, filter, true);
  } else {
    reused_ = false;
    exact_streak_ = 0;
    reference_ = current;
    candidates_ = overlapping_box_pairs(bounding_boxes(triangles, margin_), {}, ids_).pairs;
    ++rebuilds_;
  }

  const std::vector<Box> boxes = bounding_boxes(triangles, 0.0);
  // Tested on TBB's threads into one verdict per candidate, then gathered in the candidates' (sorted) order.
  enum Verdict : char { apart, overlapping, intersecting };
  std::vector<char> verdicts(candidates_.size(), apart);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, candidates_.size(), 512), [&](const auto& range) {
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const auto [a, b] = candidates_[k];
      const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
      if (!overlap(boxes[ia], boxes[ib])) continue;
      const Triangle& ta = triangles[ia];
      const Triangle& tb = triangles[ib];
      const bool hit = !triangles_share_vertex(ta, tb) && triangles_intersect(ta, tb) && (!filter || filter(a, b));
      verdicts[k] = hit ? intersecting : overlapping;
    }
  });
  TriangleCollisions result;
  for (std::size_t k = 0; k < candidates_.size(); ++k) {
    if (verdicts[k] == apart) continue;
    ++result.candidates;
    if (verdicts[k] == intersecting) result.pairs.push_back(candidates_[k]);
  }
  keep_capacity(result, capacity);
  return result;
}

}  // namespace genzi::lift
