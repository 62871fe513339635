// The stand-in body model: layout and determinism, a closed manifold human-shaped mesh, a consistent
// regressor, shape directions that mean what they say, skinning that bends without collapsing, and
// landmarks and extra-joint vertices on the right body parts.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <vector>

#include "genzi/body/standin.h"
#include "genzi/body/standin_shape.h"
#include "genzi/body/standin_skeleton.h"
#include "genzi/body/vertex_joints.h"
#include "genzi/core/npy.h"
#include "standin_lbs.h"
#include "test_paths.h"

namespace genzi::body {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;

constexpr int J = 55;
constexpr double kPi = 3.14159265358979323846;

// The arrays of one generated model in double precision.
struct Model {
  NpzArchive archive;
  std::vector<Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;
  MatrixXd weights;    // (V, 55)
  MatrixXd regressor;  // (55, V)
  std::vector<std::vector<Vector3d>> dirs;  // 20 directions of V displacements
  std::vector<int> parents;

  int V() const { return static_cast<int>(vertices.size()); }
  std::vector<Vector3d> joints_of(const std::vector<Vector3d>& verts) const {
    std::vector<Vector3d> out(J, Vector3d::Zero());
    for (int j = 0; j < J; ++j)
      for (int v = 0; v < V(); ++v) out[static_cast<std::size_t>(j)] += regressor(j, v) * verts[static_cast<std::size_t>(v)];
    return out;
  }
  std::vector<Vector3d> shaped(int direction, double amount) const {
    std::vector<Vector3d> out = vertices;
    for (int v = 0; v < V(); ++v) out[static_cast<std::size_t>(v)] += amount * dirs[static_cast<std::size_t>(direction)][static_cast<std::size_t>(v)];
    return out;
  }
};

MatrixXd matrix(const NdArray& a) {
  const std::vector<double> v = a.to_doubles();
  MatrixXd m(a.shape[0], a.shape[1]);
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) m(r, c) = v[static_cast<std::size_t>(r * m.cols() + c)];
  return m;
}

const Model& model() {
  static const Model m = [] {
    Model out;
    out.archive = make_standin_model();
    const std::vector<double> v = out.archive.at("v_template").to_doubles();
    for (std::size_t i = 0; i < v.size(); i += 3) out.vertices.emplace_back(v[i], v[i + 1], v[i + 2]);
    const std::vector<std::int64_t> f = out.archive.at("f").to_ints();
    for (std::size_t i = 0; i < f.size(); i += 3)
      out.faces.push_back({static_cast<int>(f[i]), static_cast<int>(f[i + 1]), static_cast<int>(f[i + 2])});
    out.weights = matrix(out.archive.at("weights"));
    out.regressor = matrix(out.archive.at("J_regressor"));
    const NdArray& sd = out.archive.at("shapedirs");
    const std::vector<double> s = sd.to_doubles();
    const std::int64_t S = sd.shape[2];
    out.dirs.assign(static_cast<std::size_t>(S), std::vector<Vector3d>(out.vertices.size()));
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k)
        for (std::int64_t c = 0; c < S; ++c) out.dirs[static_cast<std::size_t>(c)][i][k] = s[(i * 3 + static_cast<std::size_t>(k)) * static_cast<std::size_t>(S) + static_cast<std::size_t>(c)];
    for (const std::int64_t p : out.archive.at("kintree_table").to_ints()) out.parents.push_back(static_cast<int>(p));
    out.parents.resize(J);
    out.parents[0] = -1;
    return out;
  }();
  return m;
}

// ---------------------------------------------------------------------------------------------------
// Mesh helpers

bool segment_hits_triangle(const Vector3d& p, const Vector3d& q, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-18) return false;
  const Vector3d s = p - a;
  const double u = s.dot(h) / det;
  if (u < 0 || u > 1) return false;
  const Vector3d qv = s.cross(e1);
  const double v = d.dot(qv) / det;
  if (v < 0 || u + v > 1) return false;
  const double t = e2.dot(qv) / det;
  return t >= 0 && t <= 1;
}

// Inside test by the parity of crossings along a slightly skewed ray.
bool inside(const Model& m, const Vector3d& p) {
  const Vector3d q = p + Vector3d(0.013, 3.0, 0.007);
  int crossings = 0;
  for (const auto& t : m.faces)
    crossings += segment_hits_triangle(p, q, m.vertices[static_cast<std::size_t>(t[0])], m.vertices[static_cast<std::size_t>(t[1])],
                                       m.vertices[static_cast<std::size_t>(t[2])]);
  return crossings % 2 == 1;
}

// Pairs of triangles that share no vertex and cross each other (an edge of one through the other).
int self_intersections(const std::vector<Vector3d>& vertices, const std::vector<std::array<int, 3>>& faces) {
  constexpr double cell = 0.02;
  std::map<std::array<int, 3>, std::vector<int>> grid;
  auto key = [](const Vector3d& p) {
    return std::array<int, 3>{static_cast<int>(std::floor(p.x() / cell)), static_cast<int>(std::floor(p.y() / cell)),
                              static_cast<int>(std::floor(p.z() / cell))};
  };
  for (std::size_t f = 0; f < faces.size(); ++f) {
    Eigen::AlignedBox3d box;
    for (const int v : faces[f]) box.extend(vertices[static_cast<std::size_t>(v)]);
    const auto lo = key(box.min()), hi = key(box.max());
    for (int x = lo[0]; x <= hi[0]; ++x)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int z = lo[2]; z <= hi[2]; ++z) grid[{x, y, z}].push_back(static_cast<int>(f));
  }
  std::set<std::pair<int, int>> hits;
  for (const auto& [k, list] : grid)
    for (std::size_t i = 0; i < list.size(); ++i)
      for (std::size_t j = i + 1; j < list.size(); ++j) {
        const auto& A = faces[static_cast<std::size_t>(list[i])];
        const auto& B = faces[static_cast<std::size_t>(list[j])];
        bool shared = false;
        for (const int a : A)
          for (const int b : B) shared |= a == b;
        if (shared) continue;
        auto P = [&](int v) { return vertices[static_cast<std::size_t>(v)]; };
        bool cross = false;
        for (int e = 0; e < 3 && !cross; ++e) {
          cross |= segment_hits_triangle(P(A[static_cast<std::size_t>(e)]), P(A[static_cast<std::size_t>((e + 1) % 3)]), P(B[0]), P(B[1]), P(B[2]));
          cross |= segment_hits_triangle(P(B[static_cast<std::size_t>(e)]), P(B[static_cast<std::size_t>((e + 1) % 3)]), P(A[0]), P(A[1]), P(A[2]));
        }
        if (cross) hits.insert({std::min(list[i], list[j]), std::max(list[i], list[j])});
      }
  return static_cast<int>(hits.size());
}

double signed_volume(const std::vector<Vector3d>& vertices, const std::vector<std::array<int, 3>>& faces,
                     const std::vector<int>& face_subset, const Vector3d& apex) {
  double volume = 0;
  for (const int f : face_subset) {
    const auto& t = faces[static_cast<std::size_t>(f)];
    volume += (vertices[static_cast<std::size_t>(t[0])] - apex)
                  .dot((vertices[static_cast<std::size_t>(t[1])] - apex).cross(vertices[static_cast<std::size_t>(t[2])] - apex)) / 6.0;
  }
  return volume;
}

std::vector<int> all_faces(const Model& m) {
  std::vector<int> all(m.faces.size());
  std::iota(all.begin(), all.end(), 0);
  return all;
}

// ---------------------------------------------------------------------------------------------------

TEST(Standin, LayoutIsSmplxAndGenerationIsDeterministic) {
  const Model& m = model();
  const NpzArchive& a = m.archive;
  const std::int64_t V = m.V();
  // SMPL-X's vertex count, the features smplx reads its extra joints from at SMPL-X's ids.
  EXPECT_EQ(V, 10475);
  EXPECT_EQ(a.at("genzi_vertex_joint_ids").to_ints(),
            std::vector<std::int64_t>(kSmplxVertexJointIds.begin(), kSmplxVertexJointIds.end()));
  const std::int64_t F = a.at("f").shape[0];
  EXPECT_EQ(F, 2 * V - 4);  // a closed genus-0 surface

  struct Expect {
    const char* key;
    std::vector<std::int64_t> shape;
    DType dtype;
  };
  const std::vector<Expect> expected = {
      {"v_template", {V, 3}, DType::f32},       {"f", {F, 3}, DType::u32},
      {"shapedirs", {V, 3, 20}, DType::f32},    {"posedirs", {V, 3, 486}, DType::f32},
      {"J_regressor", {55, V}, DType::f32},     {"weights", {V, 55}, DType::f32},
      {"kintree_table", {2, 55}, DType::i64},   {"hands_componentsl", {45, 45}, DType::f32},
      {"hands_componentsr", {45, 45}, DType::f32}, {"hands_meanl", {45}, DType::f32},
      {"hands_meanr", {45}, DType::f32},        {"lmk_faces_idx", {51}, DType::i64},
      {"lmk_bary_coords", {51, 3}, DType::f32}, {"genzi_standin", {1}, DType::u8},
      {"genzi_vertex_joint_ids", {21}, DType::i64},
  };
  EXPECT_EQ(a.size(), expected.size());
  for (const Expect& e : expected) {
    ASSERT_TRUE(a.count(e.key)) << e.key;
    EXPECT_EQ(a.at(e.key).shape, e.shape) << e.key;
    EXPECT_EQ(a.at(e.key).dtype, e.dtype) << e.key;
  }

  // SMPL-X's tree (model-facts 4.2), written out here rather than taken from the generator.
  const std::vector<std::int64_t> tree = a.at("kintree_table").to_ints();
  const std::vector<int> body = {0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19};
  EXPECT_EQ(tree[0], 4294967295LL);
  for (int j = 1; j <= 21; ++j) EXPECT_EQ(tree[static_cast<std::size_t>(j)], body[static_cast<std::size_t>(j - 1)]) << j;
  for (int j = 22; j <= 24; ++j) EXPECT_EQ(tree[static_cast<std::size_t>(j)], 15);
  for (int hand = 0; hand < 2; ++hand)
    for (int finger = 0; finger < 5; ++finger) {
      const int first = 25 + 15 * hand + 3 * finger;
      EXPECT_EQ(tree[static_cast<std::size_t>(first)], 20 + hand);
      EXPECT_EQ(tree[static_cast<std::size_t>(first + 1)], first);
      EXPECT_EQ(tree[static_cast<std::size_t>(first + 2)], first + 1);
    }
  for (int j = 0; j < 55; ++j) EXPECT_EQ(tree[static_cast<std::size_t>(55 + j)], j);

  for (const double p : a.at("posedirs").to_doubles()) ASSERT_EQ(p, 0.0);
  EXPECT_EQ(a.at("genzi_standin").to_ints(), std::vector<std::int64_t>{2});
  for (const std::int64_t f : a.at("f").to_ints()) ASSERT_LT(f, V);

  // Hand pose spaces: orthonormal rows, a relaxed mean (flexed, well under a right angle per joint).
  for (const char* side : {"l", "r"}) {
    const MatrixXd c = matrix(a.at(std::string("hands_components") + side));
    EXPECT_LT((c * c.transpose() - MatrixXd::Identity(45, 45)).cwiseAbs().maxCoeff(), 1e-5) << side;
    const std::vector<double> mean = a.at(std::string("hands_mean") + side).to_doubles();
    double largest = 0, total = 0;
    for (int k = 0; k < 15; ++k) {
      const double angle = Vector3d(mean[static_cast<std::size_t>(3 * k)], mean[static_cast<std::size_t>(3 * k + 1)], mean[static_cast<std::size_t>(3 * k + 2)]).norm();
      largest = std::max(largest, angle);
      total += angle;
    }
    EXPECT_GT(total / 15, 0.08) << side;
    EXPECT_LT(largest, 0.5) << side;
  }

  // The same build generates the same bytes: regenerate (through the writer) and compare every array.
  // (The zip container also stamps each member with the time it was written.)
  const std::filesystem::path path = test::scratch_dir("standin_determinism") / "standin.npz";
  write_standin_model(path);
  const NpzArchive back = read_npz(path);
  ASSERT_EQ(back.size(), a.size());
  for (const auto& [key, array] : a) {
    EXPECT_EQ(back.at(key).shape, array.shape) << key;
    EXPECT_EQ(back.at(key).dtype, array.dtype) << key;
    EXPECT_TRUE(back.at(key).bytes == array.bytes) << key;  // not EXPECT_EQ: it would print megabytes
  }
}

TEST(Standin, MeshIsAClosedManifoldAdult) {
  const Model& m = model();
  // Every directed edge once and its reverse once: closed, oriented, each edge on exactly two faces.
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.faces)
    for (int e = 0; e < 3; ++e) ++directed[{t[static_cast<std::size_t>(e)], t[static_cast<std::size_t>((e + 1) % 3)]}];
  int bad = 0;
  for (const auto& [edge, count] : directed) bad += count != 1 || !directed.count({edge.second, edge.first});
  EXPECT_EQ(bad, 0);
  // Each vertex's faces form one fan (no pinched vertices), and the mesh is one piece of genus 0.
  std::vector<std::map<int, int>> fan(static_cast<std::size_t>(m.V()));
  for (const auto& t : m.faces)
    for (int e = 0; e < 3; ++e)
      fan[static_cast<std::size_t>(t[static_cast<std::size_t>(e)])][t[static_cast<std::size_t>((e + 1) % 3)]] = t[static_cast<std::size_t>((e + 2) % 3)];
  int pinched = 0;
  for (const auto& ring : fan) {
    if (ring.empty()) {
      ++pinched;
      continue;
    }
    int start = ring.begin()->first, cur = start;
    std::size_t steps = 0;
    do {
      const auto it = ring.find(cur);
      if (it == ring.end()) break;
      cur = it->second;
      ++steps;
    } while (cur != start && steps <= ring.size());
    pinched += steps != ring.size() || cur != start;
  }
  EXPECT_EQ(pinched, 0);
  const long edges = static_cast<long>(directed.size()) / 2;
  EXPECT_EQ(m.V() - edges + static_cast<long>(m.faces.size()), 2);
  std::vector<int> root(static_cast<std::size_t>(m.V()));
  std::iota(root.begin(), root.end(), 0);
  std::function<int(int)> find = [&](int x) { return root[static_cast<std::size_t>(x)] == x ? x : root[static_cast<std::size_t>(x)] = find(root[static_cast<std::size_t>(x)]); };
  for (const auto& t : m.faces) {
    root[static_cast<std::size_t>(find(t[0]))] = find(t[1]);
    root[static_cast<std::size_t>(find(t[1]))] = find(t[2]);
  }
  std::set<int> pieces;
  for (int v = 0; v < m.V(); ++v) pieces.insert(find(v));
  EXPECT_EQ(pieces.size(), 1u);
  EXPECT_EQ(self_intersections(m.vertices, m.faces), 0);

  // Outward faces and an adult's volume (~66 litres for 1.70 m), height and span; soles on the floor.
  const double volume = signed_volume(m.vertices, m.faces, all_faces(m), Vector3d::Zero());
  EXPECT_GT(volume, 0.055);
  EXPECT_LT(volume, 0.085);
  Eigen::AlignedBox3d box;
  for (const Vector3d& v : m.vertices) box.extend(v);
  EXPECT_NEAR(box.min().y(), standin::kFloorY, 0.002);
  EXPECT_NEAR(box.sizes().y(), 1.70, 0.01);
  EXPECT_NEAR(box.sizes().x(), 1.70 * 1.03, 0.08);  // arm span about the stature
  EXPECT_NEAR(box.center().x(), 0.0, 1e-3);          // left-right symmetric

  // Fingers and thumb stand apart: the points between neighbouring middle phalanges are outside.
  const auto& skeleton = standin::rest_skeleton();
  auto mid_phalanx = [&](bool left, int digit) {
    const int j = standin::digit_joint(left, digit, 1);
    return 0.5 * (skeleton.joints[static_cast<std::size_t>(j)] + skeleton.bone_ends[static_cast<std::size_t>(j)]);
  };
  for (const bool left : {true, false}) {
    const std::array<std::pair<int, int>, 4> neighbours = {
        {{standin::kIndex, standin::kMiddle}, {standin::kMiddle, standin::kRing}, {standin::kRing, standin::kPinky},
         {standin::kThumb, standin::kIndex}}};
    for (const auto& [a, b] : neighbours) {
      EXPECT_TRUE(inside(m, mid_phalanx(left, a)));
      EXPECT_FALSE(inside(m, 0.5 * (mid_phalanx(left, a) + mid_phalanx(left, b)))) << left << " " << a << " " << b;
    }
  }

  // The implicit surface's local fields (used by the mesher) agree with the full field near the surface.
  const standin::BodyShape shape;
  for (int v = 0; v < m.V(); v += 37) {
    const Vector3d p = m.vertices[static_cast<std::size_t>(v)] + Vector3d(0.003, -0.002, 0.001);
    const auto local = shape.local(Eigen::AlignedBox3d(p - Vector3d::Constant(0.03), p + Vector3d::Constant(0.03)));
    ASSERT_EQ(local.value(p), shape.value(p)) << v;
    EXPECT_LT(std::abs(shape.value(m.vertices[static_cast<std::size_t>(v)])), 1e-6) << v;  // vertices on the surface
  }
}

TEST(Standin, RegressorGivesTheSkeletonAndShapesMeanWhatTheySay) {
  const Model& m = model();
  const auto& skeleton = standin::rest_skeleton();
  const std::vector<Vector3d> rest = m.joints_of(m.vertices);
  for (int j = 0; j < J; ++j) {
    EXPECT_LT((rest[static_cast<std::size_t>(j)] - skeleton.joints[static_cast<std::size_t>(j)]).norm(), 1e-5) << j;
    EXPECT_NEAR(m.regressor.row(j).sum(), 1.0, 1e-5) << j;
    EXPECT_GE(m.regressor.row(j).minCoeff(), 0.0) << j;
    const int support = static_cast<int>((m.regressor.row(j).array() > 0).count());
    EXPECT_GE(support, 24) << j;
    EXPECT_LT(support, m.V() / 10) << j;
  }

  auto bone = [](const std::vector<Vector3d>& joints, int a, int b) {
    return (joints[static_cast<std::size_t>(a)] - joints[static_cast<std::size_t>(b)]).norm();
  };
  auto leg = [&](const std::vector<Vector3d>& j) { return bone(j, 1, 4) + bone(j, 4, 7); };
  auto arm = [&](const std::vector<Vector3d>& j) { return bone(j, 16, 18) + bone(j, 18, 20); };
  auto spine = [&](const std::vector<Vector3d>& j) { return bone(j, 0, 3) + bone(j, 3, 6) + bone(j, 6, 9) + bone(j, 9, 12); };
  auto stature = [](const std::vector<Vector3d>& v) {
    double lo = 1e9, hi = -1e9;
    for (const Vector3d& p : v) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
    return hi - lo;
  };
  // Half-width of the body at the waist (the trunk's widest x at y = -0.17).
  auto waist = [](const std::vector<Vector3d>& v, const std::vector<Vector3d>& rest_v) {
    double w = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (std::abs(rest_v[i].y() + 0.17) < 0.02 && std::abs(rest_v[i].x()) < 0.3) w = std::max(w, std::abs(v[i].x()));
    return w;
  };

  const double leg0 = leg(rest), arm0 = arm(rest), spine0 = spine(rest), stature0 = stature(m.vertices);
  for (int k = 0; k < 10; ++k) {
    const std::vector<Vector3d> v = m.shaped(k, 1.0);
    const std::vector<Vector3d> j = m.joints_of(v);
    SCOPED_TRACE("body shape direction " + std::to_string(k));
    double sole = 1e9;
    for (const Vector3d& p : v) sole = std::min(sole, p.y());
    EXPECT_NEAR(sole, standin::kFloorY, 0.004);  // the soles stay on the floor
    switch (k) {
      case 0:  // height
        EXPECT_NEAR(stature(v) - stature0, 0.07, 0.005);
        EXPECT_NEAR(leg(j) / leg0, 1.0 + 0.07 / 1.70, 0.005);
        EXPECT_NEAR(spine(j) / spine0, 1.0 + 0.07 / 1.70, 0.005);
        break;
      case 1:  // weight: wider at the waist, same bones
        EXPECT_GT(waist(v, m.vertices) / waist(m.vertices, m.vertices), 1.06);
        EXPECT_NEAR(leg(j), leg0, 0.003);
        EXPECT_NEAR(arm(j), arm0, 0.003);
        break;
      case 2:  // shoulders
        EXPECT_NEAR(bone(j, 16, 17) - bone(rest, 16, 17), 0.024, 0.005);
        EXPECT_NEAR(arm(j), arm0, 0.002);
        break;
      case 3:  // hips
        EXPECT_NEAR(bone(j, 1, 2) - bone(rest, 1, 2), 0.020, 0.005);
        EXPECT_NEAR(bone(j, 16, 17), bone(rest, 16, 17), 0.002);
        break;
      case 4:  // arm length
        EXPECT_NEAR(arm(j) - arm0, 0.026, 0.005);
        EXPECT_NEAR(leg(j), leg0, 0.002);
        break;
      case 5:  // leg length: longer legs, a taller body, the same arms and spine
        EXPECT_NEAR(leg(j) - leg0, 0.040, 0.006);
        EXPECT_NEAR(stature(v) - stature0, 0.040, 0.006);
        EXPECT_NEAR(arm(j), arm0, 0.002);
        EXPECT_NEAR(spine(j), spine0, 0.003);
        break;
      case 6:  // head size: head joint to the crown grows by 4.5 %
        EXPECT_NEAR(stature(v) - stature0, 0.045 * (standin::kCrownY - skeleton.joints[standin::kHead].y()), 0.003);
        EXPECT_NEAR(leg(j), leg0, 0.002);
        break;
      case 7:  // torso length
        EXPECT_NEAR(spine(j) - spine0, 0.030, 0.006);
        EXPECT_NEAR(leg(j), leg0, 0.002);
        break;
      case 8:
      case 9: {  // chest depth (at the chest) and belly (at the navel): the front moves forward
        const double y = k == 8 ? 0.02 : -0.22, reach = k == 8 ? 0.004 : 0.015;
        double before = -1, after = -1;
        for (int i = 0; i < m.V(); ++i)
          if (std::abs(m.vertices[static_cast<std::size_t>(i)].y() - y) < 0.02 && std::abs(m.vertices[static_cast<std::size_t>(i)].x()) < 0.05) {
            before = std::max(before, m.vertices[static_cast<std::size_t>(i)].z());
            after = std::max(after, v[static_cast<std::size_t>(i)].z());
          }
        EXPECT_GT(after - before, reach);
        EXPECT_NEAR(leg(j), leg0, 0.002);
        break;
      }
    }
  }
  // Expressions move the face a few millimetres and nothing else.
  for (int k = 10; k < 20; ++k) {
    double largest = 0;
    for (int i = 0; i < m.V(); ++i) {
      const double d = m.dirs[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)].norm();
      largest = std::max(largest, d);
      if (d > 1e-7) {
        EXPECT_GT(m.vertices[static_cast<std::size_t>(i)].y(), 0.19) << k;
        EXPECT_GT(m.vertices[static_cast<std::size_t>(i)].z(), 0.03) << k;
      }
    }
    EXPECT_GT(largest, 0.002) << k;
    EXPECT_LT(largest, 0.015) << k;
  }
}

TEST(Standin, SkinningBendsElbowsAndKneesWithoutCollapse) {
  const Model& m = model();
  for (int v = 0; v < m.V(); ++v) {
    ASSERT_NEAR(m.weights.row(v).sum(), 1.0, 1e-5) << v;
    ASSERT_GE(m.weights.row(v).minCoeff(), 0.0) << v;
    ASSERT_LE((m.weights.row(v).array() > 0).count(), 4) << v;
  }
  const std::vector<Vector3d> rest = m.joints_of(m.vertices);
  struct Bend {
    int joint;
    Vector3d axis_angle;
    double radius;  // of the limb there, for the region measured
  };
  const std::vector<Bend> bends = {{standin::kLeftElbow, {0, -kPi / 2, 0}, 0.04}, {standin::kRightElbow, {0, kPi / 2, 0}, 0.04},
                                   {standin::kLeftKnee, {kPi / 2, 0, 0}, 0.055}, {standin::kRightKnee, {kPi / 2, 0, 0}, 0.055}};
  for (const Bend& b : bends) {
    SCOPED_TRACE("joint " + std::to_string(b.joint));
    std::vector<Vector3d> pose(J, Vector3d::Zero());
    pose[static_cast<std::size_t>(b.joint)] = b.axis_angle;
    const auto posed = standin_test::pose_body(m.vertices, m.weights, rest, m.parents, pose);
    // The limb around the joint: faces whose corners all lie within 2.5 radii of it (at rest) and on its
    // limb. Its volume to the joint stays within 30 % (the open ends move rigidly with their bones).
    const Vector3d& joint = rest[static_cast<std::size_t>(b.joint)];
    const int parent = m.parents[static_cast<std::size_t>(b.joint)];
    std::vector<int> region;
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
      bool in = true;
      for (const int v : m.faces[f]) {
        const Eigen::Index vi = v;
        in &= (m.vertices[static_cast<std::size_t>(v)] - joint).norm() < 2.5 * b.radius &&
              m.weights(vi, b.joint) + m.weights(vi, parent) > 0.9;
      }
      if (in) region.push_back(static_cast<int>(f));
    }
    ASSERT_GT(region.size(), 50u);
    const double before = signed_volume(m.vertices, m.faces, region, joint);
    const double after = signed_volume(posed.vertices, m.faces, region, posed.joints[static_cast<std::size_t>(b.joint)]);
    EXPECT_GT(after / before, 0.7);
    EXPECT_LT(after / before, 1.2);
    // No collapse and no vertex running off: blending rotations about the joint can only pull a vertex
    // towards it (to cos 45 deg = 0.71 of its distance for an even two-bone blend at 90 deg).
    double closest = 1e9, farthest = 0;
    for (int v = 0; v < m.V(); ++v) {
      const double before_d = (m.vertices[static_cast<std::size_t>(v)] - joint).norm();
      if (before_d > 3 * b.radius || before_d < 0.2 * b.radius) continue;
      const double ratio = (posed.vertices[static_cast<std::size_t>(v)] - posed.joints[static_cast<std::size_t>(b.joint)]).norm() / before_d;
      closest = std::min(closest, ratio);
      farthest = std::max(farthest, ratio);
    }
    EXPECT_GT(closest, 0.65);
    EXPECT_LT(farthest, 1.0 + 1e-6);
    double longest = 0;
    for (const auto& t : m.faces)
      for (int e = 0; e < 3; ++e) {
        const int a = t[static_cast<std::size_t>(e)], c = t[static_cast<std::size_t>((e + 1) % 3)];
        longest = std::max(longest, (posed.vertices[static_cast<std::size_t>(a)] - posed.vertices[static_cast<std::size_t>(c)]).norm() /
                                        (m.vertices[static_cast<std::size_t>(a)] - m.vertices[static_cast<std::size_t>(c)]).norm());
      }
    EXPECT_LT(longest, 3.0);
    std::printf("joint %d bent 90 deg: local volume ratio %.3f, distance to joint ratio %.3f..%.3f, longest edge x%.2f\n",
                b.joint, after / before, closest, farthest, longest);
  }

  // Hand component 0 curls the hand: every fingertip moves towards the palm side (-y).
  const std::vector<std::int64_t> ids = m.archive.at("genzi_vertex_joint_ids").to_ints();
  const MatrixXd comps = matrix(m.archive.at("hands_componentsl"));
  std::vector<Vector3d> pose(J, Vector3d::Zero());
  for (int k = 0; k < 15; ++k) pose[static_cast<std::size_t>(25 + k)] = 1.2 * comps.row(0).segment<3>(3 * k).transpose();
  const auto curled = standin_test::pose_body(m.vertices, m.weights, rest, m.parents, pose);
  for (int tip = 11; tip < 16; ++tip) {
    const std::size_t v = static_cast<std::size_t>(ids[static_cast<std::size_t>(tip)]);
    EXPECT_LT(curled.vertices[v].y() - m.vertices[v].y(), -0.02) << tip;
  }
}

TEST(Standin, LandmarksAndExtraJointsSitOnTheirParts) {
  const Model& m = model();
  const std::vector<std::int64_t> ids = m.archive.at("genzi_vertex_joint_ids").to_ints();
  auto P = [&](int k) { return m.vertices[static_cast<std::size_t>(ids[static_cast<std::size_t>(k)])]; };
  for (const std::int64_t id : ids) ASSERT_LT(id, m.V());

  // Nose: the most forward vertex of the head.
  for (const Vector3d& v : m.vertices)
    if (v.y() > 0.2) {
      EXPECT_LE(v.z(), P(0).z() + 0.001);
    }
  EXPECT_NEAR(P(0).x(), 0.0, 0.005);
  // Eyes (right, left) on the front of the face at eye height; ears the outermost head points.
  EXPECT_LT(P(1).x(), -0.015);
  EXPECT_GT(P(2).x(), 0.015);
  for (const int k : {1, 2}) {
    EXPECT_NEAR(P(k).y(), 0.325, 0.01) << k;
    EXPECT_GT(P(k).z(), 0.075) << k;
  }
  for (const Vector3d& v : m.vertices)
    if (v.y() > 0.2) {
      EXPECT_GE(v.x(), P(3).x() - 0.002);
      EXPECT_LE(v.x(), P(4).x() + 0.002);
    }
  // Feet (left, then right): toes in front, the big one inside the small one, heels at the back, low.
  for (const int first : {5, 8}) {
    const double side = first == 5 ? 1.0 : -1.0;
    EXPECT_GT(P(first).z(), 0.15);
    EXPECT_GT(P(first + 1).z(), 0.12);
    EXPECT_LT(side * P(first).x(), side * P(first + 1).x());
    EXPECT_LT(P(first + 2).z(), -0.06);
    EXPECT_LT(P(first + 2).y(), standin::kFloorY + 0.03);
    for (const int k : {first, first + 1, first + 2}) EXPECT_GT(side * P(k).x(), 0.04) << k;
  }
  // Finger tips: the farthest vertex along each finger, next to its bone's end.
  const auto& skeleton = standin::rest_skeleton();
  const int digits[5] = {standin::kThumb, standin::kIndex, standin::kMiddle, standin::kRing, standin::kPinky};
  for (int hand = 0; hand < 2; ++hand)
    for (int d = 0; d < 5; ++d) {
      const int j = standin::digit_joint(hand == 0, digits[d], 2);
      const Vector3d a = skeleton.joints[static_cast<std::size_t>(j)], tip = skeleton.bone_ends[static_cast<std::size_t>(j)];
      const Vector3d dir = (tip - a).normalized();
      const Vector3d p = P(11 + 5 * hand + d);
      EXPECT_LT((p - tip).norm(), 0.005) << hand << " " << d;
      for (const Vector3d& v : m.vertices)
        if ((v - tip).norm() < 0.015) {
          EXPECT_LE((v - a).dot(dir), (p - a).dot(dir) + 1e-9);
        }
    }

  // Landmarks: on the front of the face, in smplx's order, the subject's right (-x) first.
  const std::vector<std::int64_t> faces = m.archive.at("lmk_faces_idx").to_ints();
  const std::vector<double> bary = m.archive.at("lmk_bary_coords").to_doubles();
  std::vector<Vector3d> lmk;
  for (int l = 0; l < 51; ++l) {
    const auto& t = m.faces[static_cast<std::size_t>(faces[static_cast<std::size_t>(l)])];
    Vector3d p = Vector3d::Zero();
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double w = bary[static_cast<std::size_t>(3 * l + k)];
      EXPECT_GE(w, -1e-6);
      sum += w;
      p += w * m.vertices[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
    }
    EXPECT_NEAR(sum, 1.0, 1e-5);
    EXPECT_GT(p.z(), 0.06) << l;
    EXPECT_GT(p.y(), 0.22) << l;
    EXPECT_LT(p.y(), 0.36) << l;
    lmk.push_back(p);
  }
  for (int l = 0; l < 5; ++l) EXPECT_LT(lmk[static_cast<std::size_t>(l)].x(), 0) << l;       // right brow
  for (int l = 5; l < 10; ++l) EXPECT_GT(lmk[static_cast<std::size_t>(l)].x(), 0) << l;      // left brow
  for (int l = 10; l < 13; ++l) EXPECT_GT(lmk[static_cast<std::size_t>(l)].y(), lmk[static_cast<std::size_t>(l + 1)].y());  // bridge runs down
  EXPECT_GT(lmk[13].z(), lmk[10].z());                                                        // to the tip
  EXPECT_LT(lmk[19].x(), lmk[22].x());                                                        // right eye outer to inner
  EXPECT_GT(lmk[28].x(), lmk[25].x());                                                        // left eye inner to outer
  EXPECT_LT(lmk[31].x(), 0);                                                                  // mouth corners
  EXPECT_GT(lmk[37].x(), 0);
  for (int l = 31; l < 51; ++l) EXPECT_LT(lmk[static_cast<std::size_t>(l)].y(), lmk[16].y()) << l;  // lips below the nose
  for (int l = 19; l < 31; ++l) EXPECT_GT(lmk[static_cast<std::size_t>(l)].y(), lmk[16].y()) << l;  // eyes above it
}

}  // namespace
}  // namespace genzi::body
