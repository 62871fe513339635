#include "synthetic_model.h"

#include <Eigen/QR>

#include <algorithm>
#include <random>
#include <vector>

#include "genzi/body/vertex_joints.h"

namespace genzi::test {
namespace {

using body::kNumHandJoints;
using body::kNumJoints;
using body::kNumLandmarks;
using body::kNumVertexJoints;

constexpr int64_t kHandDim = kNumHandJoints * 3;

std::vector<int64_t> smplx_parents() {
  std::vector<int64_t> parents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 15, 15, 15};
  for (int64_t wrist : {20, 21})
    for (int finger = 0; finger < 5; ++finger) {
      const auto first = static_cast<int64_t>(parents.size());
      parents.insert(parents.end(), {wrist, first, first + 1});
    }
  return parents;
}

}  // namespace

NpzArchive synthetic_model_npz(const SyntheticSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int64_t V = spec.vertices, F = spec.faces, S = spec.shape_components, J = kNumJoints;
  const std::vector<int64_t> parents = smplx_parents();

  // Rest joints: each child a random 5-15 cm from its parent, the legs pointing down, the arms out.
  std::vector<Eigen::Vector3d> joints(J, Eigen::Vector3d::Zero());
  for (int64_t j = 1; j < J; ++j) {
    Eigen::Vector3d step(normal(rng), normal(rng), normal(rng));
    if (j == 1 || j == 4 || j == 7) step += Eigen::Vector3d(0.3, -2, 0);
    if (j == 2 || j == 5 || j == 8) step += Eigen::Vector3d(-0.3, -2, 0);
    if (j == 16 || j == 18 || j == 20) step += Eigen::Vector3d(2, 0, 0);
    if (j == 17 || j == 19 || j == 21) step += Eigen::Vector3d(-2, 0, 0);
    joints[j] = joints[parents[j]] + step.normalized() * (0.05 + 0.1 * uniform(rng));
  }
  std::vector<int64_t> owner(V);
  std::vector<double> v_template(V * 3);
  for (int64_t v = 0; v < V; ++v) {
    owner[v] = v * J / V;  // contiguous blobs
    for (int k = 0; k < 3; ++k) v_template[v * 3 + k] = joints[owner[v]][k] + 0.03 * normal(rng);
  }
  std::vector<int64_t> faces(F * 3);
  for (int64_t f = 0; f < F; ++f) {
    const auto first = static_cast<int64_t>(uniform(rng) * static_cast<double>(V - 2));
    faces[f * 3] = first;
    faces[f * 3 + 1] = first + 1 + (f % 2);
    faces[f * 3 + 2] = first + 2 - (f % 2);
  }
  std::vector<double> shapedirs(V * 3 * S), posedirs(V * 3 * (J - 1) * 9);
  for (int64_t i = 0; i < V * 3; ++i)
    for (int64_t s = 0; s < S; ++s) shapedirs[i * S + s] = 0.02 / (1.0 + static_cast<double>(s) / 10.0) * normal(rng);
  for (double& x : posedirs) x = 0.004 * normal(rng);

  std::vector<double> regressor(J * V), weights(V * J, 0.0);
  for (int64_t j = 0; j < J; ++j) {
    double sum = 0;
    for (int64_t v = 0; v < V; ++v) {
      double& w = regressor[j * V + v];
      w = 1e-6 * uniform(rng) + (owner[v] == j ? 0.2 + uniform(rng) : 0.0);
      sum += w;
    }
    for (int64_t v = 0; v < V; ++v) regressor[j * V + v] /= sum;
  }
  for (int64_t v = 0; v < V; ++v) {
    const double own = 0.6 + 0.4 * uniform(rng);
    weights[v * J + owner[v]] += own;
    weights[v * J + std::max<int64_t>(parents[owner[v]], 0)] += 1.0 - own;
  }
  std::vector<int64_t> kintree(2 * J);
  for (int64_t j = 0; j < J; ++j) {
    kintree[j] = j == 0 ? 4294967295LL : parents[j];
    kintree[J + j] = j;
  }

  NpzArchive out;
  out["v_template"] = NdArray::from_doubles({V, 3}, v_template);
  out["f"] = NdArray::from_ints({F, 3}, faces, DType::u32);
  out["shapedirs"] = NdArray::from_doubles({V, 3, S}, shapedirs);
  out["posedirs"] = NdArray::from_doubles({V, 3, (J - 1) * 9}, posedirs);
  out["J_regressor"] = NdArray::from_doubles({J, V}, regressor);
  out["weights"] = NdArray::from_doubles({V, J}, weights);
  out["kintree_table"] = NdArray::from_ints({2, J}, kintree, DType::i64);
  if (spec.hands) {
    for (const char* side : {"l", "r"}) {
      Eigen::MatrixXd random(kHandDim, kHandDim);
      for (Eigen::Index i = 0; i < random.size(); ++i) random.data()[i] = normal(rng);
      const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = q.transpose();
      std::vector<double> mean(kHandDim);
      for (double& m : mean) m = 0.2 * normal(rng);
      out[std::string("hands_components") + side] =
          NdArray::from_doubles({kHandDim, kHandDim}, std::vector<double>(rows.data(), rows.data() + rows.size()));
      out[std::string("hands_mean") + side] = NdArray::from_doubles({kHandDim}, mean);
    }
  }
  std::vector<int64_t> lmk_faces(kNumLandmarks);
  std::vector<double> bary(kNumLandmarks * 3);
  for (int64_t l = 0; l < kNumLandmarks; ++l) {
    lmk_faces[l] = static_cast<int64_t>(uniform(rng) * static_cast<double>(F));
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += bary[l * 3 + k] = 0.05 + uniform(rng);
    for (int k = 0; k < 3; ++k) bary[l * 3 + k] /= sum;
  }
  out["lmk_faces_idx"] = NdArray::from_ints({kNumLandmarks}, lmk_faces, DType::i64);
  out["lmk_bary_coords"] = NdArray::from_doubles({kNumLandmarks, 3}, bary);
  if (spec.standin) {
    std::vector<int64_t> ids(kNumVertexJoints);
    for (int64_t i = 0; i < kNumVertexJoints; ++i) ids[i] = (i * 37 + 11) % V;
    out["genzi_standin"] = NdArray::from_ints({1}, std::vector<int64_t>{1}, DType::u8);
    out["genzi_vertex_joint_ids"] = NdArray::from_ints({kNumVertexJoints}, ids, DType::i64);
  }
  return out;
}

}  // namespace genzi::test
