#pragma once
// Exact closest point on a triangle: the Voronoi-region walk of Ericson, "Real-Time Collision Detection" §5.1.5.
// Degenerate (zero-area) triangles fall back to the closest of their three edges, so the result stays finite.
#include <Eigen/Core>
#include <algorithm>

namespace genzi::scene {

inline Eigen::Vector3f closest_point_on_segment(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                                const Eigen::Vector3f& b) {
  const Eigen::Vector3f ab = b - a;
  const float length2 = ab.squaredNorm();
  if (!(length2 > 0.f)) return a;
  const float t = std::clamp((p - a).dot(ab) / length2, 0.f, 1.f);
  return a + t * ab;
}

inline Eigen::Vector3f closest_point_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                                 const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a;
  const Eigen::Vector3f ac = c - a;
  const Eigen::Vector3f ap = p - a;
  const float d1 = ab.dot(ap);
  const float d2 = ac.dot(ap);
  if (d1 <= 0.f && d2 <= 0.f) return a;  // vertex region A

  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp);
  const float d4 = ac.dot(bp);
  if (d3 >= 0.f && d4 <= d3) return b;  // vertex region B

  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.f && d1 >= 0.f && d3 <= 0.f && d1 - d3 > 0.f) return a + (d1 / (d1 - d3)) * ab;  // edge AB

  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp);
  const float d6 = ac.dot(cp);
  if (d6 >= 0.f && d5 <= d6) return c;  // vertex region C

  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.f && d2 >= 0.f && d6 <= 0.f && d2 - d6 > 0.f) return a + (d2 / (d2 - d6)) * ac;  // edge AC

  const float va = d3 * d6 - d5 * d4;
  const float e43 = d4 - d3;
  const float e56 = d5 - d6;
  if (va <= 0.f && e43 >= 0.f && e56 >= 0.f && e43 + e56 > 0.f) return b + (e43 / (e43 + e56)) * (c - b);  // edge BC

  const float sum = va + vb + vc;
  if (!(sum > 0.f)) {
    // Zero area (or rounding made the regions inconsistent): the closest point lies on an edge.
    const Eigen::Vector3f candidates[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                                           closest_point_on_segment(p, c, a)};
    const Eigen::Vector3f* best = &candidates[0];
    for (const auto& q : candidates) {
      if ((q - p).squaredNorm() < (*best - p).squaredNorm()) best = &q;
    }
    return *best;
  }
  const float v = vb / sum;
  const float w = vc / sum;
  return a + v * ab + w * ac;  // face interior
}

}  // namespace genzi::scene
