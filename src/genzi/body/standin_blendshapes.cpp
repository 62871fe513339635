#include "genzi/body/standin_blendshapes.h"

#include <cmath>

#include "genzi/body/standin_landmarks.h"
#include "genzi/body/standin_shape.h"
#include "genzi/body/standin_skeleton.h"

namespace genzi::body::standin {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// A body edit: per joint a linear map S_j of its part about the joint. Joints move with their parents'
// maps (dJ_c = dJ_j + S_j (J_c - J_j), the pelvis by root_shift) and a vertex by the skinning blend of its
// joints' affine maps, sum_j w_vj (dJ_j + S_j (v - J_j)), which is smooth across parts and, at a joint,
// agrees with where the joint went.
struct BodyEdit {
  std::array<Matrix3d, kJoints> linear;
  Vector3d root_shift = Vector3d::Zero();
  BodyEdit() { linear.fill(Matrix3d::Zero()); }
};

Vector3d bone_direction(int j) {
  const RestSkeleton& s = rest_skeleton();
  return (s.bone_ends[static_cast<std::size_t>(j)] - s.joints[static_cast<std::size_t>(j)]).normalized();
}

// Lengthens joint j's bone by `amount` metres.
void stretch(BodyEdit& edit, int j, double amount) {
  const RestSkeleton& s = rest_skeleton();
  const double length = (s.bone_ends[static_cast<std::size_t>(j)] - s.joints[static_cast<std::size_t>(j)]).norm();
  const Vector3d u = bone_direction(j);
  edit.linear[static_cast<std::size_t>(j)] += amount / length * u * u.transpose();
}

Displacement apply(const BodyEdit& edit, const SurfaceMesh& mesh, const Eigen::MatrixXd& weights) {
  const RestSkeleton& s = rest_skeleton();
  const auto& parents = joint_parents();
  std::array<Vector3d, kJoints> shift;
  for (int j = 0; j < kJoints; ++j) {
    const int p = parents[static_cast<std::size_t>(j)];
    shift[static_cast<std::size_t>(j)] =
        p < 0 ? edit.root_shift
              : Vector3d(shift[static_cast<std::size_t>(p)] +
                         edit.linear[static_cast<std::size_t>(p)] * (s.joints[static_cast<std::size_t>(j)] - s.joints[static_cast<std::size_t>(p)]));
  }
  Displacement d(mesh.vertices.size(), Vector3d::Zero());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (int j = 0; j < kJoints; ++j) {
      const double w = weights(static_cast<Eigen::Index>(v), j);
      if (w == 0) continue;
      d[v] += w * (shift[static_cast<std::size_t>(j)] +
                   edit.linear[static_cast<std::size_t>(j)] * (mesh.vertices[v] - s.joints[static_cast<std::size_t>(j)]));
    }
  return d;
}

// Takes the mean vertical move of the soles off every vertex (a rigid shift, so the joints follow).
void keep_soles_on_floor(Displacement& d, const SurfaceMesh& mesh) {
  double sum = 0;
  int count = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    if (mesh.vertices[v].y() < kFloorY + 0.004) {
      sum += d[v].y();
      ++count;
    }
  if (count == 0) return;
  const double lift = sum / count;
  for (Vector3d& x : d) x.y() -= lift;
}

Displacement body_direction(int k, const SurfaceMesh& mesh, const Eigen::MatrixXd& weights) {
  const RestSkeleton& s = rest_skeleton();
  BodyEdit e;
  auto for_all = [&](auto&& f) {
    for (int j = 0; j < kJoints; ++j) f(j);
  };
  auto both = [](int left_joint) { return std::array<int, 2>{left_joint, on_side(false, left_joint)}; };
  switch (k) {
    case 0: {  // height: scale about the floor point below the pelvis
      const double scale = 0.07 / kStature;
      for_all([&](int j) { e.linear[static_cast<std::size_t>(j)] = scale * Matrix3d::Identity(); });
      e.root_shift = scale * (s.joints[kPelvis] - Vector3d(0, kFloorY, 0));
      break;
    }
    case 1: {  // weight: radial growth, strongest on the trunk
      std::array<double, kJoints> girth;
      girth.fill(0.01);  // hands, feet, head
      for (const int j : {kPelvis, kSpine2}) girth[static_cast<std::size_t>(j)] = 0.08;
      girth[kSpine1] = 0.10;
      girth[kSpine3] = 0.06;
      girth[kNeck] = 0.05;
      girth[kJaw] = 0.04;
      for (const int j : both(kLeftCollar)) girth[static_cast<std::size_t>(j)] = 0.04;
      for (const int j : both(kLeftHip)) girth[static_cast<std::size_t>(j)] = 0.07;
      for (const int j : both(kLeftKnee)) girth[static_cast<std::size_t>(j)] = 0.05;
      for (const int j : both(kLeftShoulder)) girth[static_cast<std::size_t>(j)] = 0.06;
      for (const int j : both(kLeftElbow)) girth[static_cast<std::size_t>(j)] = 0.04;
      for_all([&](int j) {
        // The trunk grows about the vertical through its joints, limbs about their bones.
        const bool trunk = j == kPelvis || j == kSpine1 || j == kSpine2 || j == kSpine3 || j == kNeck;
        const Vector3d u = trunk ? Vector3d::UnitY() : bone_direction(j);
        e.linear[static_cast<std::size_t>(j)] = girth[static_cast<std::size_t>(j)] * (Matrix3d::Identity() - u * u.transpose());
      });
      break;
    }
    case 2:
      for (const int j : both(kLeftCollar)) stretch(e, j, 0.012);
      break;
    case 3: {  // hips: the pelvis (and, half as much, the belly) widens in x
      const double k3 = 0.010 / s.joints[kLeftHip].x();
      e.linear[kPelvis](0, 0) = k3;
      e.linear[kSpine1](0, 0) = 0.5 * k3;
      break;
    }
    case 4:
      for (const int j : both(kLeftShoulder)) stretch(e, j, 0.014);
      for (const int j : both(kLeftElbow)) stretch(e, j, 0.012);
      break;
    case 5:
      for (const int j : both(kLeftHip)) stretch(e, j, 0.022);
      for (const int j : both(kLeftKnee)) stretch(e, j, 0.018);
      break;
    case 6:
      for (const int j : {kHead, kJaw, kLeftEye, kRightEye}) e.linear[static_cast<std::size_t>(j)] = 0.045 * Matrix3d::Identity();
      break;
    case 7:
      for (const int j : {kSpine1, kSpine2, kSpine3}) stretch(e, j, 0.010);
      break;
    case 8:
      for (const int j : {kSpine2, kSpine3}) e.linear[static_cast<std::size_t>(j)](2, 2) = 0.06;
      break;
    case 9: {  // belly: a forward bulge on the front of the abdomen, not an affine edit
      Displacement d(mesh.vertices.size(), Vector3d::Zero());
      for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
        const Vector3d& p = mesh.vertices[v];
        const double across = p.x() / 0.10, up = (p.y() + 0.22) / 0.09;
        const double front = std::clamp((p.z() + 0.02) / 0.08, 0.0, 1.0);
        d[v].z() = 0.02 * std::exp(-(across * across + up * up)) * front * front * (3 - 2 * front);
      }
      keep_soles_on_floor(d, mesh);
      return d;
    }
  }
  Displacement d = apply(e, mesh, weights);
  keep_soles_on_floor(d, mesh);
  return d;
}

// A displacement `move` at `centre`, fading as a Gaussian of width sigma; only the front of the face.
struct FaceMove {
  Vector3d centre, move;
  double sigma;
};

Displacement face_direction(int k, const BodyShape& shape, const SurfaceMesh& mesh) {
  auto at = [&](double x, double y) { return face_point(shape, x, y); };
  std::vector<FaceMove> moves;
  switch (k) {
    case 0:  // jaw open: the chin and lower lip drop
      moves = {{at(0.0, 0.228), {0, -0.010, -0.003}, 0.022}, {at(0.0, 0.240), {0, -0.006, -0.001}, 0.012}};
      break;
    case 1:  // smile: mouth corners up, out and back
      moves = {{at(-0.024, 0.248), {-0.004, 0.005, -0.002}, 0.012}, {at(0.024, 0.248), {0.004, 0.005, -0.002}, 0.012}};
      break;
    case 2:  // frown: corners down
      moves = {{at(-0.024, 0.248), {0, -0.005, 0}, 0.012}, {at(0.024, 0.248), {0, -0.005, 0}, 0.012}};
      break;
    case 3:  // brows up
      moves = {{at(-0.032, 0.348), {0, 0.005, 0}, 0.018}, {at(0.032, 0.348), {0, 0.005, 0}, 0.018}};
      break;
    case 4:  // brows together and down
      moves = {{at(-0.014, 0.346), {0.003, -0.003, 0.001}, 0.012}, {at(0.014, 0.346), {-0.003, -0.003, 0.001}, 0.012}};
      break;
    case 5:  // pucker: lips forward, corners in
      moves = {{at(0.0, 0.247), {0, 0, 0.006}, 0.014},
               {at(-0.024, 0.248), {0.004, 0, 0}, 0.010},
               {at(0.024, 0.248), {-0.004, 0, 0}, 0.010}};
      break;
    case 6:  // cheeks puff
      moves = {{at(-0.045, 0.270), {-0.004, 0, 0.003}, 0.018}, {at(0.045, 0.270), {0.004, 0, 0.003}, 0.018}};
      break;
    case 7:  // eyelids down
      moves = {{at(-0.032, 0.332), {0, -0.003, 0}, 0.009}, {at(0.032, 0.332), {0, -0.003, 0}, 0.009}};
      break;
    case 8:  // left smirk (the subject's left, +x)
      moves = {{at(0.024, 0.248), {0.003, 0.005, -0.001}, 0.012}};
      break;
    case 9:  // right smirk
      moves = {{at(-0.024, 0.248), {-0.003, 0.005, -0.001}, 0.012}};
      break;
  }
  Displacement d(mesh.vertices.size(), Vector3d::Zero());
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vector3d& p = mesh.vertices[v];
    if (p.z() < 0.03 || p.y() < 0.195) continue;  // the face's front only
    for (const FaceMove& m : moves) {
      const double r = (p - m.centre).norm() / m.sigma;
      if (r < 4) d[v] += std::exp(-0.5 * r * r) * m.move;
    }
  }
  return d;
}

}  // namespace

std::array<Displacement, kBodyShapes + kExpressions> shape_directions(const BodyShape& shape, const SurfaceMesh& mesh,
                                                                      const Eigen::MatrixXd& weights) {
  std::array<Displacement, kBodyShapes + kExpressions> dirs;
  for (int k = 0; k < kBodyShapes; ++k) dirs[static_cast<std::size_t>(k)] = body_direction(k, mesh, weights);
  for (int k = 0; k < kExpressions; ++k) dirs[static_cast<std::size_t>(kBodyShapes + k)] = face_direction(k, shape, mesh);
  return dirs;
}

}  // namespace genzi::body::standin
