#pragma once
// Body self-penetration (reference-spec §6.5 item 7, field-notes §4): collision detection without gradient,
// then torch-mesh-isect's cone distance-field penalty on the gathered triangles: differentiable torch ops where
// the vertices live, or on the CPU one autograd node with the same arithmetic (cone_penalty_cpu.h). Detection
// copies the vertices to the host.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace genzi::lift {

struct SelfPenetrationOptions {
  int64_t max_collisions = 8;          // per triangle: the output buffer holds F * max_collisions pairs
  double sigma = 0.001;                // the cone's band (m)
  double linear_max = 1000.0;          // psi is linear for -linear_max < s <= -sigma
  bool penalize_outside = true;        // the reference's setting; false: psi is 0 from s = 0 up (torch-mesh-isect's
                                       // flag: only points behind the receiving face are pushed out)
  bool filter_adjacent_parts = false;  // SMPLify-X's filter: drop pairs whose body parts are equal or adjacent
};

struct SelfCollisions {
  at::Tensor pairs;          // (P, 2) int64 on the CPU: (receiver, intruder) face indices, receiver < intruder,
                             // sorted, so the result does not depend on thread scheduling
  int64_t candidates = 0;    // AABB-overlapping pairs tested exactly
  int64_t dropped = 0;       // intersecting pairs beyond the buffer (F * max_collisions), counted, not kept
};

// Which body part each face belongs to, for filter_adjacent_parts: the part of a face is the kinematic joint
// with the largest summed skinning weight over its three vertices; parts p and q are adjacent when equal or
// parent and child. face_parts (F) int64, parents (J) int64 with -1 for the root.
struct BodyPartAdjacency {
  at::Tensor face_parts;
  std::vector<int64_t> parents;
};
BodyPartAdjacency body_part_adjacency(const at::Tensor& lbs_weights, const at::Tensor& faces,
                                      const at::Tensor& parents);

// vertices (V, 3), faces (F, 3): every pair of triangles that intersect (the 17-axis separating-axis test),
// except pairs sharing a vertex (coordinate equality) and, with the filter, pairs of adjacent parts (`parts`
// must then be given). Broad phase: a grid over the triangles' bounds (box_pairs.h). Never throws on overflow:
// beyond F * max_collisions intersecting pairs the smallest are kept and the rest counted in `dropped` (the
// part filter runs before that bound, unlike SMPLify-X's filter on the reference's full buffer). Throws
// genzi::Error for bad shapes, out-of-range faces or non-finite vertices.
SelfCollisions find_self_collisions(const at::Tensor& vertices, const at::Tensor& faces,
                                    const SelfPenetrationOptions& options = {},
                                    const BodyPartAdjacency* parts = nullptr);

class IntersectingTriangleTracker;

// find_self_collisions for many calls on one body whose vertices move a little between them (a fit's steps):
// candidate pairs found with boxes inflated by `margin` (metres) are reused while the body, rigidly aligned onto
// the pose they were found in, has moved less than that (self_collision_detect.h). Same pairs as
// find_self_collisions; `candidates` counts the reused candidates whose boxes overlap now.
// The default margin is what a fit runs fastest with: on the full-size body's 1600-step stage-1 fit the detector
// (grid broad phase, one thread) took 14.0 s at 1 mm, 20.0 s at 3 mm and 28.8 s at 6 mm. AdamW moves the hands
// by millimetres a step, so the candidates are searched again at most steps whatever the margin, and a wider
// margin only makes each search and each reusing call handle more candidates.
class SelfCollisionDetector {
 public:
  SelfCollisionDetector(const at::Tensor& faces, const SelfPenetrationOptions& options = {},
                        const BodyPartAdjacency* parts = nullptr, double margin = 0.001);
  ~SelfCollisionDetector();
  SelfCollisionDetector(const SelfCollisionDetector&) = delete;
  SelfCollisionDetector& operator=(const SelfCollisionDetector&) = delete;

  SelfCollisions detect(const at::Tensor& vertices);
  int64_t rebuilds() const;              // how often candidates were searched for (to reuse)
  int64_t exact_searches() const;        // calls answered by an exact search (the candidates left as they were)
  std::size_t cached_candidates() const;  // candidate pairs kept for reuse

 private:
  SelfPenetrationOptions options_;
  int64_t num_faces_ = 0;
  std::unique_ptr<IntersectingTriangleTracker> tracker_;
  at::Tensor labels_;  // the part labels the filter reads
  std::function<bool(int64_t, int64_t)> filter_;
};

// The penalty of `pairs` (from find_self_collisions on the same vertices): for each pair (r, q),
// sum over the vertices x of q of phi(x; r)^2 plus the vertices of r against q, with
// phi(x; T) = [d < 1] ((1 - d) psi_sigma(s))^4 (spec item 7). Differentiable in vertices, with finite gradients
// everywhere (masked branches, guarded norms; degenerate receiving triangles contribute 0). Runs on the vertices'
// device and dtype. Without pairs: a constant 0 of the vertices' dtype (no graph).
// On the CPU (automatic) one autograd node computes it (cone_penalty_cpu.h, in double, no second derivatives);
// tensor_ops, the path of other devices, is there so that their arithmetic is tested on machines without them.
enum class PenaltyEvaluation { automatic, tensor_ops };
at::Tensor self_penetration_energy(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& pairs,
                                   const SelfPenetrationOptions& options = {},
                                   PenaltyEvaluation evaluation = PenaltyEvaluation::automatic);

}  // namespace genzi::lift
