#include "genzi/body/standin.h"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "genzi/body/standin_blendshapes.h"
#include "genzi/body/standin_hands.h"
#include "genzi/body/standin_landmarks.h"
#include "genzi/body/standin_regressor.h"
#include "genzi/body/standin_shape.h"
#include "genzi/body/standin_skeleton.h"
#include "genzi/body/standin_skinning.h"
#include "genzi/body/standin_surface.h"
#include "genzi/body/standin_vertex_order.h"
#include "genzi/body/vertex_joints.h"
#include "genzi/core/log.h"

namespace genzi::body {
namespace {

using namespace standin;

constexpr std::int64_t kStandinVersion = 2;  // the marker's value; bump when the generated body changes

NdArray floats(std::vector<std::int64_t> shape, const std::vector<float>& values) {
  return NdArray::from_floats(std::move(shape), values);
}

NdArray matrix_floats(const Eigen::MatrixXd& m) {  // row-major (C order)
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) v.push_back(static_cast<float>(m(r, c)));
  return floats({m.rows(), m.cols()}, v);
}

}  // namespace

NpzArchive make_standin_model() {
  const BodyShape shape;
  SurfaceMesh mesh = build_surface(shape);
  const std::int64_t V = static_cast<std::int64_t>(mesh.vertices.size());
  const std::int64_t F = static_cast<std::int64_t>(mesh.faces.size());

  std::vector<int> parts;
  parts.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) parts.push_back(shape.part_at(v));
  // smplx takes its extra joints from SMPL-X's vertex ids: the features are renumbered there before anything is
  // computed per vertex.
  {
    const auto features = vertex_joint_ids(mesh, parts);
    const std::vector<int> order = order_moving(std::vector<int>(features.begin(), features.end()),
                                                std::vector<int>(kSmplxVertexJointIds.begin(), kSmplxVertexJointIds.end()),
                                                int(V));
    reorder_vertices(mesh, order);
    parts = reordered(parts, order);
  }
  const Eigen::MatrixXd weights = skinning_weights(mesh, parts);
  const Eigen::MatrixXd regressor = joint_regressor(mesh.vertices, rest_skeleton().joints);
  const auto directions = shape_directions(shape, mesh, weights);
  const FaceLandmarks landmarks = face_landmarks(shape, mesh, parts);

  NpzArchive out;
  std::vector<float> v_template;
  for (const Eigen::Vector3d& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) v_template.push_back(static_cast<float>(v[k]));
  out["v_template"] = floats({V, 3}, v_template);

  std::vector<std::int64_t> faces;
  for (const auto& f : mesh.faces) faces.insert(faces.end(), f.begin(), f.end());
  out["f"] = NdArray::from_ints({F, 3}, faces, DType::u32);

  constexpr int S = kBodyShapes + kExpressions;
  std::vector<float> shapedirs(static_cast<std::size_t>(V * 3 * S));
  for (std::int64_t v = 0; v < V; ++v)
    for (int k = 0; k < 3; ++k)
      for (int s = 0; s < S; ++s)
        shapedirs[static_cast<std::size_t>((v * 3 + k) * S + s)] =
            static_cast<float>(directions[static_cast<std::size_t>(s)][static_cast<std::size_t>(v)][k]);
  out["shapedirs"] = floats({V, 3, S}, shapedirs);

  constexpr std::int64_t P = (kJoints - 1) * 9;  // no pose correctives: all zero
  out["posedirs"] = floats({V, 3, P}, std::vector<float>(static_cast<std::size_t>(V * 3 * P), 0.0f));
  out["J_regressor"] = matrix_floats(regressor);
  out["weights"] = matrix_floats(weights);

  std::vector<std::int64_t> tree(2 * kJoints);
  for (int j = 0; j < kJoints; ++j) {
    const int parent = joint_parents()[static_cast<std::size_t>(j)];
    tree[static_cast<std::size_t>(j)] = parent < 0 ? 4294967295LL : parent;  // smplx files: uint32 max for the root
    tree[static_cast<std::size_t>(kJoints + j)] = j;
  }
  out["kintree_table"] = NdArray::from_ints({2, kJoints}, tree, DType::i64);

  for (const bool left : {true, false}) {
    const HandPoseSpace hand = hand_pose_space(left);
    out[left ? "hands_componentsl" : "hands_componentsr"] = matrix_floats(hand.components);
    out[left ? "hands_meanl" : "hands_meanr"] = floats({45}, std::vector<float>(hand.mean.data(), hand.mean.data() + 45));
  }

  std::vector<std::int64_t> lmk_faces(landmarks.face.begin(), landmarks.face.end());
  std::vector<float> lmk_bary;
  for (const Eigen::Vector3d& b : landmarks.bary)
    for (int k = 0; k < 3; ++k) lmk_bary.push_back(static_cast<float>(b[k]));
  out["lmk_faces_idx"] = NdArray::from_ints({kLandmarks}, lmk_faces, DType::i64);
  out["lmk_bary_coords"] = floats({kLandmarks, 3}, lmk_bary);

  const std::vector<std::int64_t> marker = {kStandinVersion};
  out["genzi_standin"] = NdArray::from_ints({1}, marker, DType::u8);
  out["genzi_vertex_joint_ids"] = NdArray::from_ints(
      {kVertexJoints}, std::vector<std::int64_t>(kSmplxVertexJointIds.begin(), kSmplxVertexJointIds.end()), DType::i64);
  return out;
}

void write_standin_model(const std::filesystem::path& npz_path) {
  const auto start = std::chrono::steady_clock::now();
  const NpzArchive model = make_standin_model();
  write_npz(npz_path, model);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  log::info("wrote the genzi STAND-IN body model (generated, not SMPL-X: " +
            std::to_string(model.at("v_template").shape[0]) + " vertices, 1.70 m) to " + npz_path.string() + " in " +
            std::to_string(seconds).substr(0, 4) + " s");
}

}  // namespace genzi::body
