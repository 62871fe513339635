// Self-penetration: detection on hand-built meshes and on the stand-in body, the buffer bound, the part
// filter, and the cone penalty against a scalar evaluation of spec §6.5 item 7 with its gradient.
#include "genzi/lift/self_penetration.h"

#include <gtest/gtest.h>
#include <torch/types.h>
#include <torch/cuda.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/body/rotations.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/error.h"
#include "gradient_check.h"

namespace genzi::lift {
namespace {

using Eigen::Vector3d;

at::Tensor dvec(std::initializer_list<std::array<double, 3>> rows) {
  at::Tensor t = torch::empty({static_cast<int64_t>(rows.size()), 3}, torch::kDouble);
  int64_t i = 0;
  for (const auto& r : rows) {
    for (int64_t k = 0; k < 3; ++k) t[i][k] = r[static_cast<std::size_t>(k)];
    ++i;
  }
  return t;
}

at::Tensor index_rows(std::initializer_list<std::array<int64_t, 3>> rows) {
  std::vector<int64_t> flat;
  for (const auto& r : rows) flat.insert(flat.end(), r.begin(), r.end());
  return torch::tensor(flat, torch::kLong).view({-1, 3});
}

// A flat receiver in z = 0 (normal +z) and an intruder with one vertex in each regime of psi for sigma = 0.2:
// linear (s = -0.5), quadratic (s = 0.05) and beyond the cone (s = 0.4); the receiver's own vertices meet the
// intruder's cone too.
at::Tensor crossing_pair_vertices() {
  return dvec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.25, 0.1, -0.5}, {0.3, 0.3, 0.05}, {0.25, 0.6, 0.4}});
}
const at::Tensor kPairFaces = index_rows({{0, 1, 2}, {3, 4, 5}});

// --- the scalar reference: plain double arithmetic, circumcentre from its defining equations ---
double scalar_phi(const Vector3d& x, const std::array<Vector3d, 3>& t, const SelfPenetrationOptions& o) {
  const Vector3d e1 = t[1] - t[0], e2 = t[2] - t[0];
  const Vector3d n = e1.cross(e2).normalized();
  Eigen::Matrix3d system;
  system.row(0) = e1;
  system.row(1) = e2;
  system.row(2) = n;
  const Vector3d c = t[0] + system.inverse() * Vector3d(e1.squaredNorm() / 2, e2.squaredNorm() / 2, 0);
  const double radius = (c - t[0]).norm();
  const double s = (x - c).dot(n);
  const double d = ((x - c) - s * n).norm() / (radius * (1 - s / o.sigma) + 1e-6);
  const double upper = o.penalize_outside ? o.sigma : 0.0;
  double psi = 0;
  if (s > -o.linear_max && s <= -o.sigma) psi = -s + 1 - o.sigma;
  if (s > -o.sigma && s < upper) {
    psi = -(1 - 2 * o.sigma) / (4 * o.sigma * o.sigma) * s * s - s / (2 * o.sigma) + (3 - 2 * o.sigma) / 4;
  }
  return d < 1 ? std::pow((1 - d) * psi, 4) : 0.0;
}

double scalar_energy(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& pairs,
                     const SelfPenetrationOptions& o) {
  auto triangle = [&](int64_t f) {
    std::array<Vector3d, 3> t;
    for (int k = 0; k < 3; ++k) {
      const int64_t v = faces[f][k].item<int64_t>();
      t[static_cast<std::size_t>(k)] = {vertices[v][0].item<double>(), vertices[v][1].item<double>(),
                                        vertices[v][2].item<double>()};
    }
    return t;
  };
  double total = 0;
  for (int64_t p = 0; p < pairs.size(0); ++p) {
    const auto r = triangle(pairs[p][0].item<int64_t>()), q = triangle(pairs[p][1].item<int64_t>());
    for (const auto& x : q) total += std::pow(scalar_phi(x, r, o), 2);
    for (const auto& x : r) total += std::pow(scalar_phi(x, q, o), 2);
  }
  return total;
}

const std::array<PenaltyEvaluation, 2> kEvaluations = {PenaltyEvaluation::automatic, PenaltyEvaluation::tensor_ops};
const char* name(PenaltyEvaluation evaluation) {
  return evaluation == PenaltyEvaluation::automatic ? "(automatic)" : "(tensor ops)";
}

TEST(SelfPenetration, CrossingPairIsFoundOnce) {
  const SelfCollisions found = find_self_collisions(crossing_pair_vertices(), kPairFaces);
  ASSERT_EQ(found.pairs.size(0), 1);
  EXPECT_EQ(found.pairs[0][0].item<int64_t>(), 0);
  EXPECT_EQ(found.pairs[0][1].item<int64_t>(), 1);
  EXPECT_EQ(found.candidates, 1);
  EXPECT_EQ(found.dropped, 0);
}

TEST(SelfPenetration, SharedVerticesSeparationAndCoplanarDisjointGiveNoPairs) {
  // Face 1 shares vertex 1 by index, face 2 shares a corner with face 0 by coordinates only (a duplicated vertex),
  // both while crossing face 0's plane; face 3 is coplanar with face 0 but disjoint; face 4 floats 1e-7 above it.
  const at::Tensor vertices = dvec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0},
                                    {0.5, 0.2, -0.5}, {0.6, 0.3, 0.5},
                                    {0, 1, 0}, {0.1, 0.4, -0.5}, {0.2, 0.5, 0.5},
                                    {0.6, 0.6, 0}, {1.5, 0.6, 0}, {0.6, 1.5, 0},
                                    {0.1, 0.1, 1e-7}, {0.4, 0.1, 1e-7}, {0.1, 0.4, 1e-7}});
  const at::Tensor faces = index_rows({{0, 1, 2}, {1, 3, 4}, {5, 6, 7}, {8, 9, 10}, {11, 12, 13}});
  const SelfCollisions found = find_self_collisions(vertices, faces);
  EXPECT_EQ(found.pairs.size(0), 0) << found.pairs;
  EXPECT_GE(found.candidates, 3);  // the boxes did overlap: the exact stage rejected them
}

// Rows of horizontal triangles pierced by columns of vertical ones: every (row, column) pair crosses.
struct Lattice {
  at::Tensor vertices, faces;
  int64_t crossings;
};
Lattice lattice(int n) {
  std::vector<double> v;
  std::vector<int64_t> f;
  auto add = [&](const std::array<std::array<double, 3>, 3>& tri) {
    for (const auto& p : tri) {
      f.push_back(static_cast<int64_t>(v.size() / 3));
      v.insert(v.end(), p.begin(), p.end());
    }
  };
  for (int i = 0; i < n; ++i) {
    const double z = 0.1 + 0.8 * i / n;
    add({{{-1, -1, z}, {3, -1, z}, {-1, 3, z}}});
    const double x = 0.05 + 0.4 * i / n;
    add({{{x, 0.1, -1}, {x, 0.2, 2}, {x, 0.3, -1}}});
  }
  return {torch::tensor(v, torch::kDouble).view({-1, 3}), torch::tensor(f, torch::kLong).view({-1, 3}),
          static_cast<int64_t>(n) * n};
}

TEST(SelfPenetration, FullBufferDropsAndCountsWithoutCrashing) {
  const Lattice mesh = lattice(10);  // 20 faces, 100 crossings
  const SelfCollisions all = find_self_collisions(mesh.vertices, mesh.faces, {.max_collisions = 8});
  EXPECT_EQ(all.pairs.size(0), mesh.crossings);
  EXPECT_EQ(all.dropped, 0);
  const SelfCollisions one = find_self_collisions(mesh.vertices, mesh.faces, {.max_collisions = 1});
  EXPECT_EQ(one.pairs.size(0), 20);
  EXPECT_EQ(one.dropped, mesh.crossings - 20);
  EXPECT_TRUE(one.pairs.equal(all.pairs.slice(0, 0, 20)));  // the smallest pairs, independent of scheduling
  const SelfCollisions none = find_self_collisions(mesh.vertices, mesh.faces, {.max_collisions = 0});
  EXPECT_EQ(none.pairs.size(0), 0);
  EXPECT_EQ(none.dropped, mesh.crossings);
}

TEST(SelfPenetration, RejectsBadInput) {
  EXPECT_THROW(find_self_collisions(torch::zeros({4, 2}, torch::kDouble), kPairFaces), Error);
  EXPECT_THROW(find_self_collisions(crossing_pair_vertices(), index_rows({{0, 1, 9}})), Error);
  EXPECT_THROW(find_self_collisions(crossing_pair_vertices(), kPairFaces, {.filter_adjacent_parts = true}), Error);
  EXPECT_THROW(find_self_collisions(crossing_pair_vertices(), kPairFaces, {.max_collisions = -1}), Error);
  at::Tensor diverged = crossing_pair_vertices();
  diverged[4][2] = std::nan("");
  EXPECT_THROW(find_self_collisions(diverged, kPairFaces), Error);
  const at::Tensor pairs = torch::tensor({0, 2}, torch::kLong).view({1, 2});
  EXPECT_THROW(self_penetration_energy(crossing_pair_vertices(), kPairFaces, pairs), Error);
  EXPECT_THROW(self_penetration_energy(crossing_pair_vertices(), kPairFaces, pairs.fill_(0), {.sigma = 0}), Error);
}

TEST(SelfPenetration, EnergyMatchesScalarFormula) {
  const at::Tensor vertices = crossing_pair_vertices();
  const at::Tensor pairs = find_self_collisions(vertices, kPairFaces).pairs;
  ASSERT_EQ(pairs.size(0), 1);
  for (const SelfPenetrationOptions& o :
       {SelfPenetrationOptions{}, SelfPenetrationOptions{.sigma = 0.2},
        SelfPenetrationOptions{.sigma = 0.2, .penalize_outside = false},
        SelfPenetrationOptions{.sigma = 0.2, .linear_max = 0.3}}) {
    const double expected = scalar_energy(vertices, kPairFaces, pairs, o);
    EXPECT_GT(expected, 0);
    for (const PenaltyEvaluation evaluation : kEvaluations) {
      EXPECT_NEAR(self_penetration_energy(vertices, kPairFaces, pairs, o, evaluation).item<double>(), expected,
                  1e-12 * expected)
          << "sigma " << o.sigma << " outside " << o.penalize_outside << " linear_max " << o.linear_max << " "
          << name(evaluation);
      const double single =
          self_penetration_energy(vertices.to(torch::kFloat), kPairFaces, pairs, o, evaluation).item<double>();
      EXPECT_NEAR(single, expected, 1e-4 * expected) << name(evaluation);
    }
  }
  // The options matter: without penalize_outside the quadratic vertex at s = +0.05 stops counting.
  EXPECT_LT(scalar_energy(vertices, kPairFaces, pairs, {.sigma = 0.2, .penalize_outside = false}),
            scalar_energy(vertices, kPairFaces, pairs, {.sigma = 0.2}));
  EXPECT_EQ(self_penetration_energy(vertices, kPairFaces, torch::zeros({0, 2}, torch::kLong)).item<double>(), 0.0);
}

TEST(SelfPenetration, GradientMatchesFiniteDifferences) {
  const at::Tensor pairs = torch::tensor({0, 1}, torch::kLong).view({1, 2});
  for (const PenaltyEvaluation evaluation : kEvaluations) {
    for (const SelfPenetrationOptions& o : {SelfPenetrationOptions{.sigma = 0.2}, SelfPenetrationOptions{.sigma = 0.001},
                                            SelfPenetrationOptions{.sigma = 0.2, .linear_max = 0.3}}) {
      auto energy = [&](const at::Tensor& v) { return self_penetration_energy(v, kPairFaces, pairs, o, evaluation); };
      const at::Tensor x0 = crossing_pair_vertices();
      const double scale = energy(x0).item<double>();
      EXPECT_LT(test::gradient_error(energy, x0), 1e-6 * std::max(1.0, scale))
          << "sigma " << o.sigma << " linear_max " << o.linear_max << " " << name(evaluation);
    }
  }
}

TEST(SelfPenetration, GradientIsFiniteOnTheAxisAndForDegenerateTriangles) {
  // Intruder vertex 3 sits on the receiver's cone axis (its circumcentre (0.5, 0.5)); face 2 is a sliver of zero area.
  const at::Tensor vertices = dvec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 0.5, -0.3}, {0.6, 0.3, 0.5},
                                    {0.2, 0.6, 0.5}, {0.3, 0.3, -1}, {0.3, 0.3, 1}, {0.3, 0.3, 2}});
  const at::Tensor faces = index_rows({{0, 1, 2}, {3, 4, 5}, {6, 7, 8}});
  const at::Tensor pairs = torch::tensor({0, 1, 0, 2}, torch::kLong).view({2, 2});
  for (const PenaltyEvaluation evaluation : kEvaluations) {
    const at::Tensor x = vertices.clone().requires_grad_(true);
    const at::Tensor e = self_penetration_energy(x, faces, pairs, {.sigma = 0.2}, evaluation);
    e.backward();
    EXPECT_TRUE(std::isfinite(e.item<double>())) << name(evaluation);
    EXPECT_GT(e.item<double>(), 0) << name(evaluation);
    EXPECT_TRUE(torch::isfinite(x.grad()).all().item<bool>()) << x.grad() << name(evaluation);
  }
}

TEST(SelfPenetration, EnergyRunsOnTheVerticesDevice) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  const at::Tensor vertices = crossing_pair_vertices();
  const at::Tensor pairs = find_self_collisions(vertices.cuda(), kPairFaces).pairs;
  ASSERT_EQ(pairs.size(0), 1);
  const at::Tensor on_device = self_penetration_energy(vertices.cuda(), kPairFaces, pairs, {.sigma = 0.2});
  EXPECT_TRUE(on_device.is_cuda());
  const at::Tensor on_host = self_penetration_energy(vertices, kPairFaces, pairs, {.sigma = 0.2});
  EXPECT_NEAR(on_device.item<double>(), on_host.item<double>(), 1e-12);
}

// --- the stand-in body ---
constexpr int64_t kLeftShoulder = 16, kLeftElbow = 18, kLeftWrist = 20;

class StandinSelfPenetration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new body::BodyModel(
        body::model_data_from_npz(body::make_standin_model(), "standin.npz", {.dtype = at::kDouble}));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }

  // Axis-angle rotations of some of the 21 body joints, (1, 21, 3); the others at rest.
  static at::Tensor body_pose(std::initializer_list<std::pair<int64_t, std::array<double, 3>>> rotations) {
    at::Tensor pose = torch::zeros({1, 21, 3}, torch::kDouble);
    for (const auto& [joint, aa] : rotations) {
      for (int64_t k = 0; k < 3; ++k) pose[0][joint - 1][k] = aa[static_cast<std::size_t>(k)];
    }
    return pose;
  }
  static at::Tensor vertices_of(const at::Tensor& pose) {
    body::BodyParams params;
    params.body_pose = pose;
    return model_->forward(params).vertices[0];
  }
  // The left arm raised forward and the elbow folded back so that the forearm passes through the chest.
  static at::Tensor arm_through_torso_pose() {
    return body_pose({{kLeftShoulder, {0, -1.5, 0}}, {kLeftElbow, {0, -2.3, 0}}});
  }
  // The left elbow folded until the forearm pinches into the upper arm.
  static at::Tensor elbow_pinch_pose() { return body_pose({{kLeftElbow, {0, -2.6, 0}}}); }

  static BodyPartAdjacency parts() {
    return body_part_adjacency(model_->data().lbs_weights, model_->faces(), model_->data().parents);
  }

  static std::string describe(const at::Tensor& pairs, const BodyPartAdjacency& labels) {
    std::ostringstream out;
    for (int64_t p = 0; p < std::min<int64_t>(pairs.size(0), 20); ++p) {
      const int64_t a = pairs[p][0].item<int64_t>(), b = pairs[p][1].item<int64_t>();
      out << "(" << a << " part " << labels.face_parts[a].item<int64_t>() << ", " << b << " part "
          << labels.face_parts[b].item<int64_t>() << ") ";
    }
    return out.str();
  }

  static body::BodyModel* model_;
};
body::BodyModel* StandinSelfPenetration::model_ = nullptr;

TEST_F(StandinSelfPenetration, RestPoseDoesNotSelfIntersect) {
  const SelfCollisions found = find_self_collisions(vertices_of(body_pose({})), model_->faces());
  EXPECT_EQ(found.pairs.size(0), 0) << describe(found.pairs, parts());
  EXPECT_EQ(found.dropped, 0);
  EXPECT_GT(found.candidates, model_->faces().size(0));  // neighbouring faces' boxes overlap everywhere
}

bool is_left_arm(int64_t part) { return part == kLeftShoulder || part == kLeftElbow || part == kLeftWrist ||
                                        (part >= 25 && part <= 39); }
bool is_torso(int64_t part) { return part == 0 || part == 3 || part == 6 || part == 9 || part == 13 || part == 14; }

TEST_F(StandinSelfPenetration, ArmThroughTorsoIsFoundAndPenalised) {
  const BodyPartAdjacency labels = parts();
  const SelfCollisions found = find_self_collisions(vertices_of(arm_through_torso_pose()), model_->faces());
  ASSERT_GT(found.pairs.size(0), 0);
  EXPECT_EQ(found.dropped, 0);
  int64_t arm_torso = 0;
  for (int64_t p = 0; p < found.pairs.size(0); ++p) {
    const int64_t a = labels.face_parts[found.pairs[p][0].item<int64_t>()].item<int64_t>();
    const int64_t b = labels.face_parts[found.pairs[p][1].item<int64_t>()].item<int64_t>();
    arm_torso += (is_left_arm(a) && is_torso(b)) || (is_torso(a) && is_left_arm(b));
  }
  EXPECT_GT(arm_torso, 0) << describe(found.pairs, labels);

  // Energy and its gradient through the body model, in the pose parameters the fit optimises.
  const at::Tensor pose = arm_through_torso_pose().requires_grad_(true);
  const at::Tensor vertices = vertices_of(pose);
  const at::Tensor energy = self_penetration_energy(vertices, model_->faces(), found.pairs);
  energy.backward();
  EXPECT_GT(energy.item<double>(), 0);
  EXPECT_TRUE(torch::isfinite(pose.grad()).all().item<bool>());
  EXPECT_GT(pose.grad().abs().max().item<double>(), 0);
}

TEST_F(StandinSelfPenetration, CpuNodeMatchesTheTensorOpsOnManyPairs) {
  for (const at::ScalarType dtype : {at::kDouble, at::kFloat}) {
    const at::Tensor posed = vertices_of(arm_through_torso_pose()).detach().to(dtype);
    const at::Tensor pairs = find_self_collisions(posed, model_->faces()).pairs;
    ASSERT_GT(pairs.size(0), 20);
    at::Tensor values[2], gradients[2];
    for (int k = 0; k < 2; ++k) {
      const at::Tensor x = posed.clone().requires_grad_(true);
      values[k] = self_penetration_energy(x, model_->faces(), pairs, {}, kEvaluations[std::size_t(k)]);
      values[k].backward();
      gradients[k] = x.grad();
    }
    const double value = values[1].item<double>();
    ASSERT_GT(value, 0);
    const double tolerance = dtype == at::kDouble ? 1e-10 : 1e-3;
    EXPECT_NEAR(values[0].item<double>(), value, tolerance * value) << c10::toString(dtype);
    const double scale = gradients[1].abs().max().item<double>();
    ASSERT_GT(scale, 0);
    EXPECT_LT((gradients[0].to(at::kDouble) - gradients[1].to(at::kDouble)).abs().max().item<double>(),
              tolerance * scale)
        << c10::toString(dtype);
  }
}

TEST_F(StandinSelfPenetration, PartFilterDropsAdjacentPartsOnly) {
  const BodyPartAdjacency labels = parts();
  auto adjacent = [&](const at::Tensor& pair) {
    const int64_t a = labels.face_parts[pair[0].item<int64_t>()].item<int64_t>();
    const int64_t b = labels.face_parts[pair[1].item<int64_t>()].item<int64_t>();
    const auto& parents = labels.parents;
    return a == b || parents[static_cast<std::size_t>(a)] == b || parents[static_cast<std::size_t>(b)] == a;
  };
  const SelfPenetrationOptions filtered{.filter_adjacent_parts = true};

  const at::Tensor pinch = vertices_of(elbow_pinch_pose());
  const SelfCollisions pinch_all = find_self_collisions(pinch, model_->faces());
  int64_t pinch_adjacent = 0;
  for (int64_t p = 0; p < pinch_all.pairs.size(0); ++p) pinch_adjacent += adjacent(pinch_all.pairs[p]);
  ASSERT_GT(pinch_adjacent, 0) << "the folded elbow should pinch: " << describe(pinch_all.pairs, labels);
  const SelfCollisions pinch_kept = find_self_collisions(pinch, model_->faces(), filtered, &labels);
  EXPECT_EQ(pinch_kept.pairs.size(0), pinch_all.pairs.size(0) - pinch_adjacent);

  const SelfCollisions through =
      find_self_collisions(vertices_of(arm_through_torso_pose()), model_->faces(), filtered, &labels);
  EXPECT_GT(through.pairs.size(0), 0);
  for (int64_t p = 0; p < through.pairs.size(0); ++p) EXPECT_FALSE(adjacent(through.pairs[p])) << p;
}

TEST_F(StandinSelfPenetration, PartsAreTheDominantJointOfEachFace) {
  const BodyPartAdjacency labels = parts();
  ASSERT_EQ(labels.face_parts.size(0), model_->faces().size(0));
  ASSERT_EQ(labels.parents.size(), 55u);
  EXPECT_EQ(labels.parents[kLeftElbow], kLeftShoulder);
  const at::Tensor weights = model_->data().lbs_weights;
  for (int64_t f : {0L, model_->faces().size(0) / 2, model_->faces().size(0) - 1}) {
    at::Tensor summed = torch::zeros({55}, torch::kDouble);
    for (int64_t k = 0; k < 3; ++k) summed += weights[model_->faces()[f][k].item<int64_t>()];
    EXPECT_EQ(labels.face_parts[f].item<int64_t>(), summed.argmax().item<int64_t>()) << "face " << f;
  }
  std::set<int64_t> distinct;
  for (int64_t f = 0; f < labels.face_parts.size(0); ++f) distinct.insert(labels.face_parts[f].item<int64_t>());
  EXPECT_GT(distinct.size(), 20u);
}

}  // namespace
}  // namespace genzi::lift

namespace genzi::lift {
namespace {

// The reusing detector must find exactly what a fresh search finds, along a path of small steps that also
// moves the body rigidly (which must not force new searches), and search afresh (for candidates or exactly) after a jump.
TEST_F(StandinSelfPenetration, DetectorMatchesFreshSearchAndReusesCandidates) {
  SelfCollisionDetector detector(model_->faces(), {}, nullptr, /*margin=*/0.005);
  const at::Tensor target = arm_through_torso_pose();
  const int steps = 12;
  for (int i = 0; i <= steps; ++i) {
    const double t = 0.98 + 0.02 * i / steps;  // the last 2% of the way into the torso, about 1 mm per step
    const at::Tensor vertices = vertices_of(target * t);
    const at::Tensor rotation = body::axis_angle_to_matrix(torch::tensor({0.0, 0.0, 0.05 * i}, torch::kDouble));
    const at::Tensor moved = vertices.matmul(rotation.t()) + torch::tensor({0.1 * i, -0.05 * i, 0.02 * i}, torch::kDouble);
    const SelfCollisions fresh = find_self_collisions(moved, model_->faces());
    const SelfCollisions reused = detector.detect(moved);
    ASSERT_TRUE(torch::equal(fresh.pairs, reused.pairs)) << "step " << i;
  }
  EXPECT_LT(detector.rebuilds() + detector.exact_searches(), steps / 2);  // most calls reused
  const int64_t before = detector.rebuilds() + detector.exact_searches();
  detector.detect(vertices_of(body_pose({})));
  EXPECT_EQ(detector.rebuilds() + detector.exact_searches(), before + 1);
}

}  // namespace
}  // namespace genzi::lift
