#include "genzi/body/export.h"

#include <torch/types.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iterator>
#include <cstring>
#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"

namespace genzi::body {
namespace {

constexpr int64_t kFreeWidth = 0;   // betas, expression: as many as the file has
constexpr int64_t kHandWidth = -1;  // 45, or 1..45 PCA coefficients with use_pca

struct ArraySpec {
  const char* name;
  ParamRows SmplxParams::*member;
  int64_t width;
  int64_t default_width;  // of the zeros written for an absent array
};

// smplx.forward's argument names, in the order the files list them.
constexpr std::array<ArraySpec, 10> kArrays = {{
    {"betas", &SmplxParams::betas, kFreeWidth, 10},
    {"global_orient", &SmplxParams::global_orient, 3, 3},
    {"body_pose", &SmplxParams::body_pose, kNumBodyJoints * 3, kNumBodyJoints * 3},
    {"left_hand_pose", &SmplxParams::left_hand_pose, kHandWidth, kHandPoseDim},
    {"right_hand_pose", &SmplxParams::right_hand_pose, kHandWidth, kHandPoseDim},
    {"jaw_pose", &SmplxParams::jaw_pose, 3, 3},
    {"leye_pose", &SmplxParams::leye_pose, 3, 3},
    {"reye_pose", &SmplxParams::reye_pose, 3, 3},
    {"expression", &SmplxParams::expression, kFreeWidth, 10},
    {"transl", &SmplxParams::transl, 3, 3},
}};

bool present(const ParamRows& rows) { return rows.rows() > 0; }

ParamRows to_rows(const at::Tensor& t) {
  const at::Tensor c = t.detach().to(at::kCPU, at::kDouble).contiguous();
  ParamRows rows(c.size(0), c.size(1));
  std::memcpy(rows.data(), c.data_ptr<double>(), sizeof(double) * static_cast<std::size_t>(c.numel()));
  return rows;
}

// A (B, width) copy of an optional (B or 1, width) input; zeros when undefined.
ParamRows input_rows(const at::Tensor& t, int64_t batch, int64_t width) {
  if (!t.defined()) return ParamRows::Zero(batch, width);
  const at::Tensor flat = t.reshape({t.size(0), width});
  return to_rows(flat.size(0) == batch ? flat : flat.expand({batch, width}));
}

void check_gender(const std::string& gender, const std::string& file) {
  require(gender == "neutral" || gender == "male" || gender == "female", "unknown gender",
          {.file = file, .field = "gender", .value = gender, .expected = "neutral | male | female"});
}

int64_t width_for(const ArraySpec& spec, const SmplxParams& params) {
  if (spec.width == kHandWidth) return params.use_pca ? kFreeWidth : kHandPoseDim;
  return spec.width;
}

void check_widths(const SmplxParams& params, const std::string& file) {
  for (const ArraySpec& spec : kArrays) {
    const ParamRows& rows = params.*spec.member;
    if (!present(rows)) continue;
    const int64_t want = width_for(spec, params);
    const bool ok = want == kFreeWidth ? (spec.width != kHandWidth || rows.cols() <= kHandPoseDim) : rows.cols() == want;
    require(ok, "parameter array has the wrong width",
            {.file = file, .field = spec.name, .value = std::to_string(rows.cols()) + " values per row",
             .expected = want == kFreeWidth ? "1..45 PCA coefficients" : std::to_string(want)});
  }
}

ParamRows json_rows(const nlohmann::json& value, const std::string& file, const char* key) {
  const Error malformed("malformed parameter array", {.file = file, .field = key, .value = value.dump().substr(0, 80),
                                                      .expected = "a list of numbers or a list of equal-length rows"});
  if (!value.is_array() || value.empty()) throw malformed;
  const bool nested = value.front().is_array();
  const std::size_t rows = nested ? value.size() : 1;
  const std::size_t cols = nested ? value.front().size() : value.size();
  ParamRows out(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows; ++r) {
    const nlohmann::json& row = nested ? value[r] : value;
    if (!row.is_array() || row.size() != cols) throw malformed;
    for (std::size_t c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw malformed;
      const double x = row[c].get<double>();
      if (!std::isfinite(x)) throw malformed;
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = x;
    }
  }
  return out;
}

void append_number(std::string& out, float x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  out.append(buffer, result.ptr);
}

}  // namespace

int64_t SmplxParams::batch() const {
  int64_t rows = 0;
  const char* first = nullptr;
  for (const ArraySpec& spec : kArrays) {
    const ParamRows& a = this->*spec.member;
    if (!present(a)) continue;
    if (first == nullptr) {
      rows = a.rows();
      first = spec.name;
    }
    require(a.rows() == rows, "parameter arrays disagree on the number of bodies",
            {.field = spec.name, .value = std::to_string(a.rows()) + " rows",
             .expected = std::to_string(rows) + " rows, as " + first});
  }
  return first ? rows : 1;
}

SmplxParams export_params(const BodyModel& model, const BodyParams& params) {
  const at::Tensor pose = model.full_pose(params);  // (B, 55, 3): what the skinning uses
  const int64_t batch = pose.size(0);
  auto joints = [&](int64_t first, int64_t count) { return to_rows(pose.narrow(1, first, count).reshape({batch, count * 3})); };
  SmplxParams out;
  out.gender = model.data().gender;
  out.use_pca = false;
  out.flat_hand_mean = true;
  out.global_orient = joints(0, 1);
  out.body_pose = joints(1, kNumBodyJoints);
  out.jaw_pose = joints(22, 1);
  out.leye_pose = joints(23, 1);
  out.reye_pose = joints(24, 1);
  out.left_hand_pose = joints(25, kNumHandJoints);
  out.right_hand_pose = joints(40, kNumHandJoints);
  out.betas = input_rows(params.betas, batch, model.options().num_betas);
  out.expression = input_rows(params.expression, batch, model.options().num_expression);
  out.transl = input_rows(params.transl, batch, 3);
  return out;
}

BodyModelOptions model_options_for(const SmplxParams& params) {
  BodyModelOptions options;
  if (present(params.betas)) options.num_betas = params.betas.cols();
  if (present(params.expression)) options.num_expression = params.expression.cols();
  options.use_pca = params.use_pca;
  options.flat_hand_mean = params.flat_hand_mean;
  if (params.use_pca) {
    const ParamRows& hand = present(params.left_hand_pose) ? params.left_hand_pose : params.right_hand_pose;
    if (present(hand)) options.num_pca_comps = hand.cols();
  }
  return options;
}

BodyParams to_body_params(const SmplxParams& params, const BodyModel& model) {
  const BodyModelOptions& have = model.options();
  const std::string file = model.data().path.string();
  require(have.use_pca == params.use_pca && have.flat_hand_mean == params.flat_hand_mean,
          "the parameters' hand convention differs from the body model's",
          {.file = file, .field = "use_pca / flat_hand_mean",
           .value = std::string(params.use_pca ? "true" : "false") + " / " + (params.flat_hand_mean ? "true" : "false"),
           .expected = std::string(have.use_pca ? "true" : "false") + " / " + (have.flat_hand_mean ? "true" : "false") +
                       " (create the model with model_options_for)"});
  params.batch();  // rows agree
  const at::TensorOptions options = model.data().v_template.options();
  auto tensor = [&](const ParamRows& rows) {
    if (!present(rows)) return at::Tensor();
    ParamRows copy = rows;  // from_blob needs a mutable pointer
    return torch::from_blob(copy.data(), {copy.rows(), copy.cols()}, at::kDouble).clone().to(options);
  };
  BodyParams out;
  out.betas = tensor(params.betas);
  out.expression = tensor(params.expression);
  out.global_orient = tensor(params.global_orient);
  out.body_pose = tensor(params.body_pose);
  out.jaw_pose = tensor(params.jaw_pose);
  out.leye_pose = tensor(params.leye_pose);
  out.reye_pose = tensor(params.reye_pose);
  out.left_hand_pose = tensor(params.left_hand_pose);
  out.right_hand_pose = tensor(params.right_hand_pose);
  out.transl = tensor(params.transl);
  return out;
}

// The npz files hold the file convention of export.h; this checks `params` is in it.
void check_file_convention(const SmplxParams& params, const std::string& file) {
  require(!params.use_pca && params.flat_hand_mean, "npz parameter files hold full axis-angle hands with the mean included",
          {.file = file, .field = "use_pca / flat_hand_mean", .expected = "false / true (use export_params)"});
  require(params.model_type == "smplx", "unknown model type", {.file = file, .field = "model_type", .value = params.model_type, .expected = "smplx"});
  check_gender(params.gender, file);
  check_widths(params, file);
}

// `rows`, or zeros of `width` columns when the array is absent.
ParamRows rows_or_zeros(const ParamRows& rows, int64_t batch, int64_t width) {
  return present(rows) ? rows : ParamRows::Zero(batch, width);
}

void write_params_npz(const std::filesystem::path& path, const SmplxParams& params) {
  const std::string file = path.string();
  check_file_convention(params, file);
  const int64_t batch = params.batch();
  NpzMembers members;
  for (const ArraySpec& spec : kArrays) {
    const ParamRows rows = rows_or_zeros(params.*spec.member, batch, spec.default_width);
    const std::vector<float> values(rows.data(), rows.data() + rows.size());
    members.emplace_back(spec.name, serialize_npy(NdArray::from_floats({rows.rows(), rows.cols()}, values)));
  }
  members.emplace_back("gender", serialize_npy_string(params.gender, "gender"));
  members.emplace_back("model_type", serialize_npy_string(params.model_type, "model_type"));
  // Stored, not deflated, as np.savez writes it.
  write_npz_members(path, members, /*compress=*/false);
}

void write_blender_animation_npz(const std::filesystem::path& path, const SmplxParams& params, double frame_rate) {
  const std::string file = path.string();
  check_file_convention(params, file);
  require(std::isfinite(frame_rate) && frame_rate > 0, "frame rate must be positive",
          {.file = file, .field = "mocap_frame_rate", .value = std::to_string(frame_rate), .expected = "> 0"});
  const int64_t batch = params.batch();
  // The add-on's pose order: the 55 joints of SMPL-X, 3 axis-angle values each.
  const ParamRows* parts[] = {&params.global_orient, &params.body_pose, &params.jaw_pose, &params.leye_pose,
                              &params.reye_pose,     &params.left_hand_pose, &params.right_hand_pose};
  const int64_t widths[] = {3, kNumBodyJoints * 3, 3, 3, 3, 45, 45};
  ParamRows poses(batch, kNumJoints * 3);
  int64_t column = 0;
  for (std::size_t i = 0; i < std::size(parts); ++i) {
    poses.middleCols(column, widths[i]) = rows_or_zeros(*parts[i], batch, widths[i]);
    column += widths[i];
  }
  const ParamRows trans = rows_or_zeros(params.transl, batch, 3);
  const ParamRows betas = rows_or_zeros(params.betas, batch, 10);  // a sequence has one shape: the first row
  const std::vector<double> pose_values(poses.data(), poses.data() + poses.size());
  const std::vector<double> trans_values(trans.data(), trans.data() + trans.size());
  const std::vector<double> beta_values(betas.data(), betas.data() + betas.cols());
  const double rate[] = {frame_rate};
  write_npz_members(path,
                    {{"trans", serialize_npy(NdArray::from_doubles({batch, 3}, trans_values))},
                     {"gender", serialize_npy_string(params.gender, "gender")},
                     {"mocap_frame_rate", serialize_npy(NdArray::from_doubles({}, rate))},
                     {"betas", serialize_npy(NdArray::from_doubles({betas.cols()}, beta_values))},
                     {"poses", serialize_npy(NdArray::from_doubles({batch, kNumJoints * 3}, pose_values))}},
                    /*compress=*/false);
}

void write_params_json(const std::filesystem::path& path, const SmplxParams& params) {
  check_widths(params, path.string());
  params.batch();
  nlohmann::ordered_json j;
  j["model_type"] = params.model_type;
  j["gender"] = params.gender;
  j["use_pca"] = params.use_pca;
  j["flat_hand_mean"] = params.flat_hand_mean;
  for (const ArraySpec& spec : kArrays) {
    const ParamRows& rows = params.*spec.member;
    if (!present(rows)) continue;
    nlohmann::json list = nlohmann::json::array();
    for (Eigen::Index r = 0; r < rows.rows(); ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index c = 0; c < rows.cols(); ++c) row.push_back(rows(r, c));
      list.push_back(std::move(row));
    }
    j[spec.name] = std::move(list);
  }
  // One line per key keeps the file readable and diffable (dump(2) would put every number on its own line).
  std::string text = "{\n";
  for (auto it = j.begin(); it != j.end(); ++it)
    text += "  " + nlohmann::json(it.key()).dump() + ": " + it.value().dump() + (std::next(it) == j.end() ? "\n" : ",\n");
  text += "}\n";
  write_file_atomically(path, text);
}

SmplxParams read_params_json(const std::filesystem::path& path) {
  const std::string file = path.string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error("invalid JSON", {.file = file, .value = e.what()});
  }
  require(j.is_object(), "parameter file must hold a JSON object", {.file = file, .expected = "{\"body_pose\": [...], ...}"});
  SmplxParams out;
  auto text = [&](const char* key, std::string& target) {
    if (!j.contains(key)) return;
    require(j[key].is_string(), "expected a string", {.file = file, .field = key, .value = j[key].dump()});
    target = j[key].get<std::string>();
  };
  auto flag = [&](const char* key, bool& target) {
    if (!j.contains(key)) return;
    require(j[key].is_boolean(), "expected true or false", {.file = file, .field = key, .value = j[key].dump()});
    target = j[key].get<bool>();
  };
  text("model_type", out.model_type);
  text("gender", out.gender);
  flag("use_pca", out.use_pca);
  flag("flat_hand_mean", out.flat_hand_mean);
  require(out.model_type == "smplx", "unknown model type", {.file = file, .field = "model_type", .value = out.model_type, .expected = "smplx"});
  check_gender(out.gender, file);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key == "model_type" || key == "gender" || key == "use_pca" || key == "flat_hand_mean") continue;
    const auto spec = std::find_if(kArrays.begin(), kArrays.end(), [&](const ArraySpec& s) { return key == s.name; });
    if (spec == kArrays.end()) {
      std::string known = "model_type, gender, use_pca, flat_hand_mean";
      for (const ArraySpec& s : kArrays) known += std::string(", ") + s.name;
      throw Error("unknown key in parameter file", {.file = file, .field = key, .expected = known});
    }
    out.*(spec->member) = json_rows(it.value(), file, spec->name);
  }
  check_widths(out, file);
  try {
    out.batch();
  } catch (const Error& e) {
    throw e.with_file(file);
  }
  return out;
}

void write_mesh(const std::filesystem::path& path, const at::Tensor& vertices, const at::Tensor& faces) {
  const std::string file = path.string();
  const bool shape_ok = vertices.defined() && vertices.size(-1) == 3 &&
                        (vertices.dim() == 2 || (vertices.dim() == 3 && vertices.size(0) == 1)) && faces.defined() &&
                        faces.dim() == 2 && faces.size(1) == 3;
  require(shape_ok, "mesh arrays have the wrong shape", {.file = file, .field = "vertices / faces", .expected = "(V, 3) and (F, 3)"});
  const at::Tensor v = vertices.detach().reshape({-1, 3}).to(at::kCPU, at::kFloat).contiguous();
  const at::Tensor f = faces.to(at::kCPU, at::kLong).contiguous();
  const int64_t num_vertices = v.size(0), num_faces = f.size(0);
  const float* pv = v.data_ptr<float>();
  const int64_t* pf = f.data_ptr<int64_t>();
  for (int64_t i = 0; i < num_faces * 3; ++i)
    require(pf[i] >= 0 && pf[i] < num_vertices, "face index out of range",
            {.file = file, .field = "faces", .value = std::to_string(pf[i]), .expected = "< " + std::to_string(num_vertices)});
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::string out;
  if (ext == ".obj") {
    out = "# genzi SMPL-X mesh: " + std::to_string(num_vertices) + " vertices, " + std::to_string(num_faces) + " faces\n";
    out.reserve(out.size() + static_cast<std::size_t>(num_vertices) * 36 + static_cast<std::size_t>(num_faces) * 20);
    for (int64_t i = 0; i < num_vertices; ++i) {
      out += 'v';
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        append_number(out, pv[i * 3 + k]);
      }
      out += '\n';
    }
    for (int64_t i = 0; i < num_faces; ++i)
      out += "f " + std::to_string(pf[i * 3] + 1) + ' ' + std::to_string(pf[i * 3 + 1] + 1) + ' ' +
             std::to_string(pf[i * 3 + 2] + 1) + '\n';
  } else if (ext == ".ply") {
    out = "ply\nformat binary_little_endian 1.0\ncomment genzi SMPL-X mesh\nelement vertex " + std::to_string(num_vertices) +
          "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(num_faces) +
          "\nproperty list uchar int vertex_indices\nend_header\n";
    out.append(reinterpret_cast<const char*>(pv), sizeof(float) * static_cast<std::size_t>(num_vertices) * 3);
    for (int64_t i = 0; i < num_faces; ++i) {
      out += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) {
        const auto index = static_cast<std::int32_t>(pf[i * 3 + k]);
        out.append(reinterpret_cast<const char*>(&index), sizeof index);
      }
    }
  } else {
    throw Error("unknown mesh format", {.file = file, .value = ext, .expected = ".obj | .ply"});
  }
  write_file_atomically(path, out);
}

}  // namespace genzi::body
