// The torch side of self-penetration: tensor checks and host copies for the detector, the part labels for
// its filter, and the cone penalty as batched tensor ops over all pairs at once (the path of other devices; the
// CPU's is cone_penalty_cpu.cpp).
#include "genzi/lift/self_penetration.h"

#include <fmt/format.h>
#include <torch/types.h>

#include <string>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/lift/cone_penalty_cpu.h"
#include "genzi/lift/self_collision_detect.h"

namespace genzi::lift {
namespace {

std::string shape_of(const at::Tensor& t) {
  if (!t.defined()) return "undefined";
  std::string s = "(";
  for (int64_t d = 0; d < t.dim(); ++d) s += fmt::format("{}{}", d ? ", " : "", t.size(d));
  return s + ")";
}

void require_rows(const at::Tensor& t, int64_t width, const char* name, bool floating) {
  require(t.defined() && t.dim() == 2 && t.size(1) == width, std::string(name) + " has the wrong shape",
          {.field = name, .value = shape_of(t), .expected = fmt::format("(N, {})", width)});
  require(floating ? t.is_floating_point() : !t.is_floating_point() && t.scalar_type() != at::kBool,
          std::string(name) + " has the wrong dtype",
          {.field = name, .value = std::string(c10::toString(t.scalar_type())),
           .expected = floating ? "float32 or float64" : "an integer type"});
}

void require_options(const SelfPenetrationOptions& options) {
  require(options.sigma > 0, "the cone height must be positive",
          {.field = "sigma", .value = std::to_string(options.sigma), .expected = "> 0"});
  require(options.linear_max > options.sigma, "the linear range must reach beyond the cone",
          {.field = "linear_max", .value = std::to_string(options.linear_max),
           .expected = "> sigma = " + std::to_string(options.sigma)});
  require(options.max_collisions >= 0, "the per-face collision buffer cannot be negative",
          {.field = "max_collisions", .value = std::to_string(options.max_collisions), .expected = ">= 0"});
}

// sqrt that is exact for x > 0 and has a zero (not infinite) derivative at x = 0.
at::Tensor safe_sqrt(const at::Tensor& x) {
  const at::Tensor positive = x > 0;
  return torch::where(positive, torch::where(positive, x, torch::ones_like(x)).sqrt(), torch::zeros_like(x));
}

at::Tensor rowwise_dot(const at::Tensor& a, const at::Tensor& b) { return (a * b).sum(-1); }

// For each pair p: sum over the three points points[p] of phi(x; triangles[p])^2, the cone distance field of
// the receiving triangle (spec §6.5 item 7). triangles and points are (P, 3, 3).
at::Tensor cone_penalty(const at::Tensor& triangles, const at::Tensor& points, const SelfPenetrationOptions& options) {
  const double sigma = options.sigma;
  const bool double_precision = triangles.scalar_type() == at::kDouble;
  // Below this |cross| (twice the area) the triangle has no usable normal or circumcircle: it receives no penalty.
  const double min_doubled_area = double_precision ? 1e-24 : 1e-14;

  const at::Tensor v0 = triangles.select(1, 0), v1 = triangles.select(1, 1), v2 = triangles.select(1, 2);
  const at::Tensor cross = torch::cross(v1 - v0, v2 - v0, -1);
  const at::Tensor cross_sq = rowwise_dot(cross, cross);
  const at::Tensor usable = cross_sq > min_doubled_area * min_doubled_area;
  const at::Tensor safe_cross_sq = torch::where(usable, cross_sq, torch::ones_like(cross_sq));
  const at::Tensor cross_norm = safe_cross_sq.sqrt();
  const at::Tensor normal = cross / cross_norm.unsqueeze(-1);

  const at::Tensor alpha = v0 - v2, beta = v1 - v2;
  const at::Tensor alpha_sq = rowwise_dot(alpha, alpha), beta_sq = rowwise_dot(beta, beta);
  const at::Tensor towards_centre = alpha_sq.unsqueeze(-1) * beta - beta_sq.unsqueeze(-1) * alpha;
  const at::Tensor circumcentre =
      v2 + torch::cross(towards_centre, torch::cross(alpha, beta, -1), -1) / (2 * safe_cross_sq).unsqueeze(-1);
  const at::Tensor gamma = alpha - beta;
  const at::Tensor radius = safe_sqrt(rowwise_dot(gamma, gamma) * alpha_sq * beta_sq) / (2 * cross_norm);

  const at::Tensor offset = points - circumcentre.unsqueeze(1);  // (P, 3, 3)
  const at::Tensor height = rowwise_dot(offset, normal.unsqueeze(1));    // s, (P, 3)
  const at::Tensor radial = offset - height.unsqueeze(-1) * normal.unsqueeze(1);
  // psi is zero from sigma (or 0 without penalize_outside) upwards and beyond -linear_max: nothing to compute there,
  // and masking before the division keeps the cone's denominator away from zero.
  const double upper = options.penalize_outside ? sigma : 0.0;
  const at::Tensor active = usable.unsqueeze(1) & (height < upper) & (height > -options.linear_max);
  const at::Tensor denominator = radius.unsqueeze(1) * (1 - height / sigma) + 1e-6;
  const at::Tensor axis_distance =
      safe_sqrt(rowwise_dot(radial, radial)) / torch::where(active, denominator, torch::ones_like(denominator));

  const at::Tensor linear = -height + 1 - sigma;
  const at::Tensor quadratic =
      -(1 - 2 * sigma) / (4 * sigma * sigma) * height * height - height / (2 * sigma) + (3 - 2 * sigma) / 4;
  const at::Tensor psi = torch::where(height <= -sigma, linear, quadratic);
  const at::Tensor inside = active & (axis_distance < 1);
  const at::Tensor phi = torch::where(inside, ((1 - axis_distance) * psi).pow(4), torch::zeros_like(psi));
  return phi.pow(2).sum(1);
}

}  // namespace

BodyPartAdjacency body_part_adjacency(const at::Tensor& lbs_weights, const at::Tensor& faces,
                                      const at::Tensor& parents) {
  require_rows(faces, 3, "faces", false);
  require(lbs_weights.defined() && lbs_weights.dim() == 2 && lbs_weights.is_floating_point(),
          "the skinning weights must be a float (V, J) matrix",
          {.field = "lbs_weights", .value = shape_of(lbs_weights), .expected = "(V, J) floating point"});
  const int64_t num_joints = lbs_weights.size(1);
  require(parents.defined() && parents.dim() == 1 && parents.size(0) == num_joints,
          "there must be one parent per joint",
          {.field = "parents", .value = shape_of(parents), .expected = fmt::format("({})", num_joints)});
  const at::Tensor face_indices = faces.to(at::kCPU, at::kLong);
  const int64_t num_vertices = lbs_weights.size(0);
  require(face_indices.numel() == 0 ||
              (face_indices.min().item<int64_t>() >= 0 && face_indices.max().item<int64_t>() < num_vertices),
          "face refers to a vertex that has no skinning weights",
          {.field = "faces", .expected = fmt::format("indices in [0, {})", num_vertices)});

  const at::Tensor weights = lbs_weights.detach().to(at::kCPU, at::kDouble);
  const at::Tensor summed = weights.index_select(0, face_indices.reshape(-1)).view({-1, 3, num_joints}).sum(1);
  BodyPartAdjacency result;
  result.face_parts = summed.argmax(1);
  const at::Tensor parent_list = parents.to(at::kCPU, at::kLong).contiguous();
  result.parents.assign(parent_list.data_ptr<int64_t>(), parent_list.data_ptr<int64_t>() + num_joints);
  for (int64_t j = 0; j < num_joints; ++j) {
    const int64_t p = result.parents[static_cast<std::size_t>(j)];
    require(p >= -1 && p < num_joints, "a parent is not a joint",
            {.field = fmt::format("parents[{}]", j), .value = std::to_string(p),
             .expected = fmt::format("-1 or a joint index below {}", num_joints)});
  }
  return result;
}

namespace {

std::vector<Eigen::Vector3d> host_vertex_list(const at::Tensor& vertices) {
  require_rows(vertices, 3, "vertices", true);
  const at::Tensor host = vertices.detach().to(at::kCPU, at::kDouble).contiguous();
  require(torch::isfinite(host).all().item<bool>(), "vertices must be finite to search for self-collisions",
          {.field = "vertices", .value = "NaN or infinity", .expected = "finite coordinates"});
  std::vector<Eigen::Vector3d> list(static_cast<std::size_t>(vertices.size(0)));
  const double* v = host.data_ptr<double>();
  for (std::size_t i = 0; i < list.size(); ++i) list[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return list;
}

std::vector<std::array<int64_t, 3>> host_face_list(const at::Tensor& faces) {
  require_rows(faces, 3, "faces", false);
  const at::Tensor host = faces.to(at::kCPU, at::kLong).contiguous();
  std::vector<std::array<int64_t, 3>> list(static_cast<std::size_t>(faces.size(0)));
  const int64_t* f = host.data_ptr<int64_t>();
  for (std::size_t i = 0; i < list.size(); ++i) list[i] = {f[3 * i], f[3 * i + 1], f[3 * i + 2]};
  return list;
}

// The adjacent-parts filter of SMPLify-X, or no filter. `labels` keeps the part labels alive for the filter.
CollisionFilter part_filter(const SelfPenetrationOptions& options, const BodyPartAdjacency* parts, int64_t num_faces,
                            at::Tensor& labels) {
  if (!options.filter_adjacent_parts) return {};
  require(parts != nullptr && parts->face_parts.defined() && parts->face_parts.numel() == num_faces,
          "filtering adjacent parts needs one part label per face (body_part_adjacency)",
          {.field = "parts", .value = parts && parts->face_parts.defined() ? shape_of(parts->face_parts) : "none",
           .expected = fmt::format("({})", num_faces)});
  labels = parts->face_parts.to(at::kCPU, at::kLong).contiguous();
  const int64_t num_parts = static_cast<int64_t>(parts->parents.size());
  require(labels.min().item<int64_t>() >= 0 && labels.max().item<int64_t>() < num_parts,
          "a face's part has no parent entry",
          {.field = "parts.face_parts", .expected = fmt::format("labels in [0, {})", num_parts)});
  return [labels = labels.data_ptr<int64_t>(), &parents = parts->parents](int64_t a, int64_t b) {
    const int64_t pa = labels[a], pb = labels[b];
    return pa != pb && parents[static_cast<std::size_t>(pa)] != pb && parents[static_cast<std::size_t>(pb)] != pa;
  };
}

SelfCollisions to_self_collisions(const TriangleCollisions& found, int64_t capacity) {
  if (found.dropped > 0) {
    log::debug(fmt::format("self-collision buffer full ({} pairs): {} intersecting pairs dropped", capacity,
                           found.dropped));
  }
  SelfCollisions result;
  result.pairs = torch::empty({static_cast<int64_t>(found.pairs.size()), 2}, torch::kLong);
  int64_t* out = result.pairs.data_ptr<int64_t>();
  for (const auto& [a, b] : found.pairs) {
    *out++ = a;
    *out++ = b;
  }
  result.candidates = found.candidates;
  result.dropped = found.dropped;
  return result;
}

}  // namespace

SelfCollisions find_self_collisions(const at::Tensor& vertices, const at::Tensor& faces,
                                    const SelfPenetrationOptions& options, const BodyPartAdjacency* parts) {
  require_options(options);
  const std::vector<Eigen::Vector3d> vertex_list = host_vertex_list(vertices);
  const std::vector<std::array<int64_t, 3>> face_list = host_face_list(faces);
  const int64_t num_faces = faces.size(0);
  at::Tensor labels;
  const CollisionFilter filter = part_filter(options, parts, num_faces, labels);
  const int64_t capacity = num_faces * options.max_collisions;
  return to_self_collisions(find_intersecting_triangles(vertex_list, face_list, capacity, filter), capacity);
}

SelfCollisionDetector::SelfCollisionDetector(const at::Tensor& faces, const SelfPenetrationOptions& options,
                                             const BodyPartAdjacency* parts, double margin)
    : options_(options),
      num_faces_(faces.size(0)),
      tracker_(std::make_unique<IntersectingTriangleTracker>(host_face_list(faces), margin)) {
  require_options(options);
  filter_ = part_filter(options, parts, num_faces_, labels_);
}

SelfCollisionDetector::~SelfCollisionDetector() = default;

SelfCollisions SelfCollisionDetector::detect(const at::Tensor& vertices) {
  const int64_t capacity = num_faces_ * options_.max_collisions;
  return to_self_collisions(tracker_->find(host_vertex_list(vertices), capacity, filter_), capacity);
}

int64_t SelfCollisionDetector::rebuilds() const { return tracker_->rebuilds(); }

int64_t SelfCollisionDetector::exact_searches() const { return tracker_->exact_searches(); }

std::size_t SelfCollisionDetector::cached_candidates() const { return tracker_->cached_candidates(); }

at::Tensor self_penetration_energy(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& pairs,
                                   const SelfPenetrationOptions& options, PenaltyEvaluation evaluation) {
  require_rows(vertices, 3, "vertices", true);
  require_rows(faces, 3, "faces", false);
  require_rows(pairs, 2, "pairs", false);
  require_options(options);
  if (pairs.size(0) == 0) return vertices.new_zeros({});
  const int64_t num_faces = faces.size(0);
  require(pairs.min().item<int64_t>() >= 0 && pairs.max().item<int64_t>() < num_faces,
          "a collision pair names a face that does not exist",
          {.field = "pairs", .expected = fmt::format("face indices in [0, {})", num_faces)});

  const auto device = vertices.device();
  // Each pair both ways round, (a, b) then (b, a), so that one cone_penalty call covers both directions: its
  // hundred-odd small ops and their backward nodes cost more than the arithmetic on a few hundred pairs.
  const at::Tensor pair_list = pairs.to(device, at::kLong);
  const at::Tensor both_ways = at::cat({pair_list, pair_list.flip(1)}, 0);
  const at::Tensor pair_faces = faces.to(device, at::kLong).index_select(0, both_ways.reshape(-1));
  const bool on_cpu = device.is_cpu() && (vertices.scalar_type() == at::kFloat || vertices.scalar_type() == at::kDouble);
  if (on_cpu && evaluation == PenaltyEvaluation::automatic) {
    const int64_t num_vertices = vertices.size(0);
    require(pair_faces.numel() == 0 ||
                (pair_faces.min().item<int64_t>() >= 0 && pair_faces.max().item<int64_t>() < num_vertices),
            "a face of a collision pair refers to a vertex that does not exist",
            {.field = "faces", .expected = fmt::format("indices in [0, {})", num_vertices)});
    return cone_penalty_on_cpu(vertices, pair_faces.view({-1, 2, 3}), options);
  }
  const at::Tensor triangles = vertices.index_select(0, pair_faces.reshape(-1)).view({-1, 2, 3, 3});
  return cone_penalty(triangles.select(1, 0), triangles.select(1, 1), options).sum();
}

}  // namespace genzi::lift
