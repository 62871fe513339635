#pragma once
// SMPL-X parameters and meshes on disk, in the forms the smplx Python package and the SMPL-X Blender add-on
// read: an npz (and its JSON twin) keyed by smplx's forward() argument names, and OBJ / PLY meshes.
//
// The convention written (field-notes §3): every rotation is axis-angle; body_pose is (B, 63), never a
// VPoser latent; left/right_hand_pose are the full (B, 45) axis-angle of the finger joints *including* the
// hand mean, i.e. the rotations the skinning actually used. So a file reloads with
//   smplx.create(path, model_type='smplx', use_pca=False, flat_hand_mean=True, num_betas=..., ...)
// whatever hand settings produced it, and the add-on (which sets finger rotations directly) shows the same
// hands. Reloading such a file with flat_hand_mean=False would add the mean a second time.
// The JSON twin states the convention in use_pca / flat_hand_mean, so hand-written JSON may also give PCA
// coefficients or poses relative to the mean; the npz always holds the convention above.
#include <Eigen/Core>

#include <filesystem>
#include <string>

#include "genzi/body/body_model.h"

namespace genzi::body {

using ParamRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SmplxParams {
  std::string model_type = "smplx";
  std::string gender = "neutral";  // neutral | male | female
  bool use_pca = false;            // hand poses are PCA coefficients (JSON only)
  bool flat_hand_mean = true;      // hand poses already include the mean (smplx's flat_hand_mean=True)
  // (B, width) each, smplx's names and widths; an array with no rows is absent and means zeros.
  ParamRows betas, expression;                  // (B, num_betas), (B, num_expression)
  ParamRows global_orient, jaw_pose, leye_pose, reye_pose, transl;  // (B, 3)
  ParamRows body_pose;                          // (B, 63)
  ParamRows left_hand_pose, right_hand_pose;    // (B, 45), or (B, num_pca_comps) with use_pca

  // Rows shared by the arrays present (1 if none); throws genzi::Error when they disagree.
  int64_t batch() const;
};

// The parameters of a forward pass in the file convention (hands expanded from PCA, mean included).
SmplxParams export_params(const BodyModel& model, const BodyParams& params);

// What a BodyModel must be created with to read `params` (component counts from the array widths).
BodyModelOptions model_options_for(const SmplxParams& params);

// Tensors for `model` (its dtype and device); throws when the hand convention or a width does not match it.
BodyParams to_body_params(const SmplxParams& params, const BodyModel& model);

// npz: float32 arrays under smplx's argument names, gender and model_type as numpy unicode scalars (no
// pickles; np.load(..., allow_pickle=False) reads it). Absent arrays are written as zeros. Atomic.
void write_params_npz(const std::filesystem::path& path, const SmplxParams& params);

// The SMPL-X Blender add-on's animation npz (its "Add animation" import, AMASS layout), one frame per batch row:
// trans (N, 3), poses (N, 165) = global_orient | body_pose | jaw | leye | reye | left hand | right hand, betas
// (num_betas,) from the first row, gender, mocap_frame_rate; float64. Coordinates are those of the parameters
// (a genzi fit is in the world frame, +z up). Atomic.
void write_blender_animation_npz(const std::filesystem::path& path, const SmplxParams& params, double frame_rate = 30.0);

// JSON: {"model_type", "gender", "use_pca", "flat_hand_mean", and each array as a list of rows}. Atomic.
void write_params_json(const std::filesystem::path& path, const SmplxParams& params);
// Reads that format; an array may also be one flat row. Unknown keys and malformed values are errors.
SmplxParams read_params_json(const std::filesystem::path& path);

// One mesh: vertices (V, 3) or (1, V, 3), faces (F, 3); any dtype and device. The format follows the
// extension: .obj (text) or .ply (binary little-endian). Atomic.
void write_mesh(const std::filesystem::path& path, const at::Tensor& vertices, const at::Tensor& faces);

}  // namespace genzi::body
