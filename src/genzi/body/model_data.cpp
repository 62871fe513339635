#include "genzi/body/model_data.h"

#include <torch/types.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>

#include "genzi/core/error.h"
#include "genzi/core/tensor_io.h"

namespace genzi::body {
namespace {

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) out += (i ? ", " : "") + std::to_string(shape[i]);
  return out + (shape.size() == 1 ? ",)" : ")");
}

// One expected dimension: its value and the symbol the error message shows for it ("V", "J", ...).
struct Dim {
  int64_t size;
  const char* symbol = nullptr;
};

std::string expected_text(std::initializer_list<Dim> dims) {
  std::string symbolic = "(", numeric = "(";
  bool any_symbol = false;
  for (const Dim& d : dims) {
    const char* sep = symbolic.size() > 1 ? ", " : "";
    symbolic += sep;
    symbolic += d.symbol ? std::string(d.symbol) : std::to_string(d.size);
    numeric += sep;
    numeric += std::to_string(d.size);
    any_symbol = any_symbol || d.symbol;
  }
  const char* close = dims.size() == 1 ? ",)" : ")";
  numeric += close;
  if (!any_symbol) return numeric;
  symbolic += close;
  symbolic += " = ";
  return symbolic + numeric;
}

// Checks each array against the layout and converts it, naming the file and key in every error.
class Reader {
 public:
  Reader(const NpzArchive& archive, const std::filesystem::path& origin, at::ScalarType dtype)
      : archive_(archive), origin_(origin.string()), dtype_(dtype) {}

  bool has(const std::string& key) const { return archive_.count(key) > 0; }

  const NdArray& array(const std::string& key, const std::string& expected) const {
    const auto it = archive_.find(key);
    if (it == archive_.end())
      throw Error("SMPL-X model file lacks a required array",
                  {.file = origin_, .field = key, .value = "missing", .expected = expected});
    return it->second;
  }

  // The array `key` with exactly the shape `dims`.
  const NdArray& shaped(const std::string& key, std::initializer_list<Dim> dims) const {
    const std::string expected = expected_text(dims);
    const NdArray& a = array(key, expected);
    bool ok = a.shape.size() == dims.size();
    std::size_t i = 0;
    for (const Dim& d : dims) ok = ok && a.shape[i++] == d.size;
    if (!ok) fail(key, "array has the wrong shape", shape_text(a.shape), expected);
    return a;
  }

  // The rank-`rank` array `key` whose every size is positive (the sizes the layout is derived from).
  const NdArray& ranked(const std::string& key, std::size_t rank, const std::string& expected) const {
    const NdArray& a = array(key, expected);
    bool ok = a.shape.size() == rank;
    for (int64_t s : a.shape) ok = ok && s > 0;
    if (!ok) fail(key, "array has the wrong shape", shape_text(a.shape), expected);
    return a;
  }

  at::Tensor floats(const std::string& key, const NdArray& a) const {
    if (a.dtype == DType::boolean) fail(key, "array has the wrong dtype", "bool", "floating point or integer");
    const at::Tensor t = to_tensor(a).to(dtype_);
    if (!at::isfinite(t).all().item<bool>()) fail(key, "array holds NaN or infinite values", "non-finite", "finite numbers");
    return t;
  }

  // Integer indices in [0, bound), as int64.
  at::Tensor indices(const std::string& key, const NdArray& a, int64_t bound, const char* bound_name) const {
    const at::Tensor flat = to_tensor(a).to(at::kDouble).reshape({-1});
    const at::Tensor wrong = (flat < 0) | (flat >= static_cast<double>(bound)) | (flat != flat.trunc());  // NaN too
    if (wrong.any().item<bool>()) {
      const int64_t first = wrong.nonzero()[0][0].item<int64_t>();
      fail(key, "index out of range", std::to_string(flat[first].item<double>()),
           "integers 0 <= index < " + std::string(bound_name) + " = " + std::to_string(bound));
    }
    return flat.to(at::kLong).view(a.shape);
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what, const std::string& value,
                         const std::string& expected) const {
    throw Error(what, {.file = origin_, .field = key, .value = value, .expected = expected});
  }

 private:
  const NpzArchive& archive_;
  std::string origin_;
  at::ScalarType dtype_;
};

std::string gender_from_name(const std::filesystem::path& path) {
  std::string stem = path.stem().string();
  std::transform(stem.begin(), stem.end(), stem.begin(), [](unsigned char c) { return std::tolower(c); });
  if (stem.find("female") != std::string::npos) return "female";
  if (stem.find("male") != std::string::npos) return "male";
  return "neutral";
}

// The first bytes decide: a zip (npz) goes on, a pickle (the official .pkl) gets told to use the npz.
void check_container(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open SMPL-X model file", {.file = path.string(), .expected = "a readable .npz file"});
  std::array<char, 4> magic{};
  in.read(magic.data(), magic.size());
  const bool is_zip = in.gcount() == 4 && magic[0] == 'P' && magic[1] == 'K';
  const bool is_pickle = in.gcount() >= 1 && static_cast<unsigned char>(magic[0]) == 0x80;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (is_pickle || (ext == ".pkl" && !is_zip))
    throw Error("official SMPL-X .pkl files are not supported (they need Python pickle and chumpy); "
                "use the .npz from the same download, e.g. models_smplx_v1_1/models/smplx/SMPLX_NEUTRAL.npz",
                {.file = path.string(), .value = "pickle", .expected = "SMPLX_{NEUTRAL,MALE,FEMALE}.npz"});
  if (!is_zip)
    throw Error("not an .npz (zip) file", {.file = path.string(), .expected = "SMPLX_{NEUTRAL,MALE,FEMALE}.npz"});
}

NdArray floats_to_array(const at::Tensor& t) {
  return from_tensor(t.scalar_type() == at::kDouble ? t : t.to(at::kFloat));
}

NdArray ints_to_array(const at::Tensor& t, DType dtype) {
  const at::Tensor c = t.detach().cpu().to(at::kLong).contiguous();
  return NdArray::from_ints(c.sizes().vec(), std::span<const int64_t>(c.data_ptr<int64_t>(), c.numel()), dtype);
}

}  // namespace

const char* model_kind_name(ModelKind kind) { return kind == ModelKind::standin ? "standin" : "smplx"; }

ModelData ModelData::to(c10::Device target, at::ScalarType dtype) const {
  ModelData out = *this;
  auto cast = [&](at::Tensor& t) {
    if (t.defined()) t = t.to(target, dtype);
  };
  auto move = [&](at::Tensor& t) {
    if (t.defined()) t = t.to(target);
  };
  for (at::Tensor* t : {&out.v_template, &out.shapedirs, &out.posedirs, &out.j_regressor, &out.lbs_weights,
                        &out.hands_components_left, &out.hands_components_right, &out.hands_mean_left,
                        &out.hands_mean_right, &out.lmk_bary_coords})
    cast(*t);
  for (at::Tensor* t : {&out.faces, &out.parents, &out.lmk_faces_idx, &out.vertex_joint_ids}) move(*t);
  return out;
}

ModelData model_data_from_npz(const NpzArchive& archive, const std::filesystem::path& origin,
                              const LoadOptions& options) {
  require(options.dtype == at::kFloat || options.dtype == at::kDouble, "body model dtype must be float32 or float64",
          {.file = origin.string(), .value = c10::toString(options.dtype), .expected = "float32 | float64"});
  const Reader r(archive, origin, options.dtype);
  ModelData d;
  d.path = origin;
  d.gender = gender_from_name(origin);
  d.kind = r.has("genzi_standin") ? ModelKind::standin : ModelKind::smplx;

  const NdArray& v_template = r.ranked("v_template", 2, "(V, 3)");
  const int64_t V = v_template.shape[0];
  r.shaped("v_template", {{V, "V"}, {3}});
  d.v_template = r.floats("v_template", v_template);

  const NdArray& kintree = r.shaped("kintree_table", {{2}, {kNumJoints, "J"}});
  const int64_t J = kNumJoints;
  const std::vector<int64_t> tree = kintree.to_ints();
  d.parent_list.assign(tree.begin(), tree.begin() + J);
  d.parent_list[0] = -1;  // the files store a uint32 sentinel here
  for (int64_t j = 1; j < J; ++j)
    if (d.parent_list[j] < 0 || d.parent_list[j] >= j)
      r.fail("kintree_table", "joint parent out of order", "parent of joint " + std::to_string(j) + " = " +
             std::to_string(d.parent_list[j]), "0 <= parent < joint index (parents come first)");
  d.parents = torch::tensor(d.parent_list, at::kLong);

  const NdArray& faces = r.ranked("f", 2, "(F, 3)");
  const int64_t F = faces.shape[0];
  r.shaped("f", {{F, "F"}, {3}});
  d.faces = r.indices("f", faces, V, "V");

  d.j_regressor = r.floats("J_regressor", r.shaped("J_regressor", {{J, "J"}, {V, "V"}}));
  d.lbs_weights = r.floats("weights", r.shaped("weights", {{V, "V"}, {J, "J"}}));

  const NdArray& shapedirs = r.ranked("shapedirs", 3, "(V, 3, S) with S >= 10");
  const int64_t S = shapedirs.shape[2];
  if (S < 10) r.fail("shapedirs", "too few shape components", shape_text(shapedirs.shape), "(V, 3, S) with S >= 10");
  r.shaped("shapedirs", {{V, "V"}, {3}, {S, "S"}});
  d.shapedirs = r.floats("shapedirs", shapedirs);
  if (S >= kShapeSpaceDim + kExpressionSpaceDim) {
    d.num_shape_components = kShapeSpaceDim;
    d.expression_offset = kShapeSpaceDim;
    d.num_expression_components = kExpressionSpaceDim;
  } else {  // v1.0 layout, as smplx reads it: 10 shape, expression from column 10
    d.num_shape_components = 10;
    d.expression_offset = 10;
    d.num_expression_components = std::min<int64_t>(S - 10, 10);
  }

  const int64_t P = (J - 1) * 9;
  const at::Tensor posedirs = r.floats("posedirs", r.shaped("posedirs", {{V, "V"}, {3}, {P, "(J-1)*9"}}));
  d.posedirs = posedirs.reshape({V * 3, P}).t().contiguous();

  const std::array<const char*, 4> hand_keys = {"hands_componentsl", "hands_componentsr", "hands_meanl", "hands_meanr"};
  const bool any_hands = std::any_of(hand_keys.begin(), hand_keys.end(), [&](const char* k) { return r.has(k); });
  if (any_hands) {  // all four or none: hand PCA is optional only as a whole
    d.hands_components_left = r.floats(hand_keys[0], r.shaped(hand_keys[0], {{kHandPoseDim}, {kHandPoseDim}}));
    d.hands_components_right = r.floats(hand_keys[1], r.shaped(hand_keys[1], {{kHandPoseDim}, {kHandPoseDim}}));
    d.hands_mean_left = r.floats(hand_keys[2], r.shaped(hand_keys[2], {{kHandPoseDim}}));
    d.hands_mean_right = r.floats(hand_keys[3], r.shaped(hand_keys[3], {{kHandPoseDim}}));
  }

  d.lmk_faces_idx = r.indices("lmk_faces_idx", r.shaped("lmk_faces_idx", {{kNumLandmarks}}), F, "F");
  d.lmk_bary_coords = r.floats("lmk_bary_coords", r.shaped("lmk_bary_coords", {{kNumLandmarks}, {3}}));

  if (r.has("genzi_vertex_joint_ids") || d.kind == ModelKind::standin) {
    const char* key = "genzi_vertex_joint_ids";
    d.vertex_joint_ids = r.indices(key, r.shaped(key, {{kNumVertexJoints}}), V, "V");
  } else {
    const int64_t largest = *std::max_element(kSmplxVertexJointIds.begin(), kSmplxVertexJointIds.end());
    if (largest >= V)
      r.fail("v_template", "too few vertices for the SMPL-X extra-joint vertex ids", shape_text(v_template.shape),
             "(10475, 3); other meshes need genzi_standin and genzi_vertex_joint_ids");
    d.vertex_joint_ids = torch::tensor(std::vector<int64_t>(kSmplxVertexJointIds.begin(), kSmplxVertexJointIds.end()), at::kLong);
  }
  return options.device.is_cpu() ? d : d.to(options.device, options.dtype);
}

ModelData load_model_data(const std::filesystem::path& path, const LoadOptions& options) {
  check_container(path);
  return model_data_from_npz(read_npz(path), path, options);
}

NpzArchive model_data_to_npz(const ModelData& d) {
  NpzArchive out;
  const int64_t V = d.num_vertices(), J = d.num_joints();
  out["v_template"] = floats_to_array(d.v_template);
  out["f"] = ints_to_array(d.faces, DType::u32);
  out["shapedirs"] = floats_to_array(d.shapedirs);
  out["posedirs"] = floats_to_array(d.posedirs.t().reshape({V, 3, -1}));
  out["J_regressor"] = floats_to_array(d.j_regressor);
  out["weights"] = floats_to_array(d.lbs_weights);
  std::vector<int64_t> tree(2 * J);
  for (int64_t j = 0; j < J; ++j) {
    tree[j] = j == 0 ? 4294967295LL : d.parent_list[j];  // the official uint32 root sentinel
    tree[J + j] = j;
  }
  out["kintree_table"] = NdArray::from_ints({2, J}, tree, DType::i64);
  if (d.has_hand_pca()) {
    out["hands_componentsl"] = floats_to_array(d.hands_components_left);
    out["hands_componentsr"] = floats_to_array(d.hands_components_right);
    out["hands_meanl"] = floats_to_array(d.hands_mean_left);
    out["hands_meanr"] = floats_to_array(d.hands_mean_right);
  }
  out["lmk_faces_idx"] = ints_to_array(d.lmk_faces_idx, DType::i64);
  out["lmk_bary_coords"] = floats_to_array(d.lmk_bary_coords);
  if (d.kind == ModelKind::standin) {
    const std::vector<int64_t> one = {1};
    out["genzi_standin"] = NdArray::from_ints({1}, one, DType::u8);
    out["genzi_vertex_joint_ids"] = ints_to_array(d.vertex_joint_ids, DType::i64);
  }
  return out;
}

}  // namespace genzi::body
