#pragma once
// The SMPL-X model as stored in its .npz: a plain struct of tensors (smplx's buffers) plus what the file
// says about itself, and the loader that checks every array against the layout before anything uses it.
//
// Accepted files: the official SMPL-X v1.0 / v1.1 npz (SMPLX_{NEUTRAL,MALE,FEMALE}.npz) and genzi stand-in
// models in the same layout (npz keys as in model-facts §4.1):
//   v_template (V,3)  f (F,3)  J_regressor (J,V)  kintree_table (2,J)  weights (V,J)
//   shapedirs (V,3,S)  posedirs (V,3,(J-1)*9)  lmk_faces_idx (51)  lmk_bary_coords (51,3)
//   optional as a set: hands_componentsl/r (45,45), hands_meanl/r (45)
//   stand-in only: genzi_standin (any shape; its presence is the marker) and
//                  genzi_vertex_joint_ids (21) ints, the extra-joint vertices in smplx's order
// with J = 55. Pickled members (joint2num, part2num, ...) are skipped by the npz reader.
#include <ATen/core/Tensor.h>
#include <c10/core/Device.h>
#include <c10/core/ScalarType.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "genzi/body/vertex_joints.h"
#include "genzi/core/npy.h"

namespace genzi::body {

enum class ModelKind { smplx, standin };
const char* model_kind_name(ModelKind kind);  // "smplx" | "standin"

inline constexpr int64_t kShapeSpaceDim = 300;        // v1.1: shapedirs[..., :300] is body shape
inline constexpr int64_t kExpressionSpaceDim = 100;   // v1.1: shapedirs[..., 300:400] is expression
inline constexpr int64_t kHandPoseDim = kNumHandJoints * 3;  // 45

struct ModelData {
  std::filesystem::path path;
  ModelKind kind = ModelKind::smplx;
  std::string gender = "neutral";  // "neutral" | "male" | "female", from the file name

  // Float tensors share one dtype (chosen at load); index tensors are int64. Shapes as smplx stores them.
  at::Tensor v_template;       // (V, 3) rest vertices, metres, +y up, facing +z
  at::Tensor faces;            // (F, 3) int64
  at::Tensor shapedirs;        // (V, 3, S): every shape and expression direction in the file
  at::Tensor posedirs;         // ((J-1)*9, V*3): the file's (V, 3, P) reshaped and transposed, as smplx does
  at::Tensor j_regressor;      // (J, V)
  at::Tensor lbs_weights;      // (V, J)
  at::Tensor parents;          // (J) int64, parents[0] = -1 (the file's uint32 sentinel)
  at::Tensor hands_components_left;   // (45, 45), rows are PCA components; undefined without hand PCA
  at::Tensor hands_components_right;
  at::Tensor hands_mean_left;         // (45) relaxed mean hand pose; undefined without hand PCA
  at::Tensor hands_mean_right;
  at::Tensor lmk_faces_idx;           // (51) int64
  at::Tensor lmk_bary_coords;         // (51, 3)
  at::Tensor vertex_joint_ids;        // (21) int64: nose, reye, leye, rear, lear, 3 + 3 foot, 5 + 5 tips

  // Where the shape and expression directions sit in shapedirs. v1.1 (S >= 400): body 0..299 and
  // expression 300..399. Older files (S < 400, typically 20): 10 body at 0..9, expression from 10 on.
  int64_t num_shape_components = 0;
  int64_t expression_offset = 0;
  int64_t num_expression_components = 0;

  std::vector<int64_t> parent_list;  // parents on the host, for the kinematic-chain loop

  int64_t num_vertices() const { return v_template.size(0); }
  int64_t num_faces() const { return faces.size(0); }
  int64_t num_joints() const { return j_regressor.size(0); }
  bool has_hand_pca() const { return hands_components_left.defined(); }
  at::ScalarType dtype() const { return v_template.scalar_type(); }
  c10::Device device() const { return v_template.device(); }

  // A copy with every float tensor cast to `dtype` and every tensor moved to `device`.
  ModelData to(c10::Device device, at::ScalarType dtype) const;
};

struct LoadOptions {
  at::ScalarType dtype = at::kFloat;  // float32, or float64 for tests and finite differences
  c10::Device device = c10::Device(c10::kCPU);
};

// Reads and checks the npz. Throws genzi::Error naming the file and key, with the found and expected
// shape, for a missing or mis-shaped array, and a clear error for an official .pkl (use the .npz).
ModelData load_model_data(const std::filesystem::path& path, const LoadOptions& options = {});

// Checks an archive already in memory (`origin` names it in errors) and builds the holder from it.
ModelData model_data_from_npz(const NpzArchive& archive, const std::filesystem::path& origin,
                              const LoadOptions& options = {});

// The inverse of model_data_from_npz, in the file layout (float32 arrays, uint32 faces, int64 indices,
// the uint32 root sentinel; the stand-in marker and vertex-joint ids for kind standin). Writing it with
// genzi::write_npz gives a file load_model_data reads back to the same holder.
NpzArchive model_data_to_npz(const ModelData& data);

}  // namespace genzi::body
