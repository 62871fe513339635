#include "genzi/views/views_json.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"

namespace genzi::views {
namespace {

using nlohmann::json;

template <class Matrix>
json matrix_json(const Matrix& m) {
  json rows = json::array();
  for (int r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

json vector_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// Reading with errors that name the file and the key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  const json& member(const json& object, const std::string& key, const std::string& where) const {
    if (!object.is_object() || !object.contains(key)) fail("missing key", where + key, "", "the key to be present");
    return object.at(key);
  }
  double number(const json& value, const std::string& where) const {
    if (!value.is_number()) fail("not a number", where, value.dump(), "a number");
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail("not a finite number", where, value.dump(), "a finite number");
    return x;
  }
  int integer(const json& value, const std::string& where) const {
    if (!value.is_number_integer()) fail("not an integer", where, value.dump(), "an integer");
    return value.get<int>();
  }
  Eigen::Vector3d vec3(const json& value, const std::string& where) const {
    if (!value.is_array() || value.size() != 3) fail("not a 3-vector", where, value.dump(), "[x, y, z]");
    return {number(value[0], where + "[0]"), number(value[1], where + "[1]"), number(value[2], where + "[2]")};
  }
  template <int N>
  Eigen::Matrix<double, N, N> matrix(const json& value, const std::string& where) const {
    Eigen::Matrix<double, N, N> m;
    if (!value.is_array() || value.size() != N) fail("not a square matrix of the right size", where, "", std::to_string(N) + " rows");
    for (int r = 0; r < N; ++r) {
      const json& row = value[r];
      if (!row.is_array() || row.size() != N) fail("matrix row of the wrong size", where, row.dump(), std::to_string(N) + " numbers");
      for (int c = 0; c < N; ++c) m(r, c) = number(row[c], where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
    return m;
  }
  [[noreturn]] void fail(const std::string& message, const std::string& field, const std::string& value,
                         const std::string& expected) const {
    throw Error(message, {.file = file_, .field = field, .value = value, .expected = expected});
  }

 private:
  std::string file_;
};

json parse(const std::filesystem::path& path) {
  const std::string text = read_file(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error("not valid JSON", {.file = path.string(), .value = e.what()});
  }
}

}  // namespace

void write_views_json(const std::filesystem::path& path, const ViewSet& set) {
  json views = json::array();
  for (const View& view : set.views) {
    const geometry::Camera& c = view.camera;
    views.push_back({{"id", view.id},
                     {"eye", vector_json(c.eye)},
                     {"look_at", vector_json(c.look_at)},
                     {"up", vector_json(c.up)},
                     {"fov_deg", c.fov_deg},
                     {"width", c.width},
                     {"height", c.height},
                     {"znear", c.znear},
                     {"zfar", c.zfar},
                     {"intrinsics", matrix_json(c.intrinsics())},
                     {"world_to_camera", matrix_json(c.world_to_camera())},
                     {"visibility_ratio", view.visibility_ratio ? json(*view.visibility_ratio) : json(nullptr)}});
  }
  const json root = {{"file_to_world", matrix_json(set.file_to_world)},
                     {"point_file", vector_json(set.point_file)},
                     {"point_world", vector_json(set.point_world)},
                     {"views", views}};
  write_file_atomically(path, root.dump(2) + "\n");
}

ViewSet read_views_json(const std::filesystem::path& path) {
  const json root = parse(path);
  const Reader in(path.string());
  ViewSet set;
  set.file_to_world = in.matrix<4>(in.member(root, "file_to_world", ""), "file_to_world");
  set.point_file = in.vec3(in.member(root, "point_file", ""), "point_file");
  set.point_world = in.vec3(in.member(root, "point_world", ""), "point_world");
  const json& views = in.member(root, "views", "");
  if (!views.is_array()) in.fail("not a list", "views", "", "a list of views");
  for (std::size_t k = 0; k < views.size(); ++k) {
    const json& v = views[k];
    const std::string where = "views[" + std::to_string(k) + "].";
    View view;
    view.id = in.integer(in.member(v, "id", where), where + "id");
    geometry::Camera& c = view.camera;
    c.eye = in.vec3(in.member(v, "eye", where), where + "eye");
    c.look_at = in.vec3(in.member(v, "look_at", where), where + "look_at");
    c.up = in.vec3(in.member(v, "up", where), where + "up");
    c.fov_deg = in.number(in.member(v, "fov_deg", where), where + "fov_deg");
    c.width = in.integer(in.member(v, "width", where), where + "width");
    c.height = in.integer(in.member(v, "height", where), where + "height");
    c.znear = in.number(in.member(v, "znear", where), where + "znear");
    c.zfar = in.number(in.member(v, "zfar", where), where + "zfar");
    if (!(c.fov_deg > 0 && c.fov_deg < 180)) in.fail("field of view out of range", where + "fov_deg", std::to_string(c.fov_deg), "in (0, 180)");
    if (c.width <= 0 || c.height <= 0) in.fail("image size must be positive", where + "width", std::to_string(c.width) + "x" + std::to_string(c.height), "> 0");
    if (!(c.znear > 0 && c.zfar > c.znear)) in.fail("clip planes out of order", where + "znear", std::to_string(c.znear) + ", " + std::to_string(c.zfar), "0 < znear < zfar");
    if (!((c.eye - c.look_at).norm() > 0)) in.fail("eye and look_at coincide", where + "eye", "", "distinct points");
    const Eigen::Matrix4d view_matrix = in.matrix<4>(in.member(v, "world_to_camera", where), where + "world_to_camera");
    if (!view_matrix.isApprox(c.world_to_camera(), 1e-6)) {
      in.fail("world_to_camera does not match eye, look_at and up", where + "world_to_camera", "", "the matrix they define");
    }
    const Eigen::Matrix3d k_matrix = in.matrix<3>(in.member(v, "intrinsics", where), where + "intrinsics");
    if (!k_matrix.isApprox(c.intrinsics(), 1e-6)) {
      in.fail("intrinsics do not match fov_deg and the image size", where + "intrinsics", "", "the matrix they define");
    }
    const json& ratio = in.member(v, "visibility_ratio", where);
    if (!ratio.is_null()) view.visibility_ratio = in.number(ratio, where + "visibility_ratio");
    set.views.push_back(view);
  }
  return set;
}

std::vector<Eigen::Vector3d> read_eyes_json(const std::filesystem::path& path, const scene::Normalization& normalization) {
  const json root = parse(path);
  const Reader in(path.string());
  std::string frame = "file";
  if (root.is_object() && root.contains("frame")) {
    const json& f = root.at("frame");
    if (!f.is_string() || (f != "file" && f != "world")) in.fail("unknown frame", "frame", f.dump(), "\"file\" or \"world\"");
    frame = f.get<std::string>();
  }
  const json& eyes = in.member(root, "eyes", "");
  if (!eyes.is_array() || eyes.empty()) in.fail("not a non-empty list", "eyes", "", "a list of [x, y, z]");
  std::vector<Eigen::Vector3d> world;
  for (std::size_t k = 0; k < eyes.size(); ++k) {
    const Eigen::Vector3d eye = in.vec3(eyes[k], "eyes[" + std::to_string(k) + "]");
    world.push_back(frame == "file" ? normalization.to_world(eye) : eye);
  }
  return world;
}

}  // namespace genzi::views
