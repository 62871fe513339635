#include "genzi/scene/normalize.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>
#include <vector>

#include "genzi/core/error.h"

namespace genzi::scene {
namespace {

struct UnitInfo {
  const char* name;
  double metres;
};
constexpr std::array<UnitInfo, 4> known_units{{{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}}};

std::string metres_text(double metres) { return fmt::format("{:.3g} m", metres); }

// The axis index of 'y' / 'z' in file coordinates.
int axis_index(char up) { return up == 'y' ? 1 : 2; }

// Area-weighted orientation of the surface along one axis, as fractions of the total area.
struct Facing {
  double net = 0;       // sum of area * n_axis: > 0 when more surface faces +axis than -axis
  double absolute = 0;  // sum of area * |n_axis|: how much surface faces along the axis at all
};

std::array<Facing, 3> surface_facing(const TriangleMesh& mesh) {
  std::array<Facing, 3> out{};
  double total = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.positions[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[f[2]].cast<double>();
    const Eigen::Vector3d n2 = (b - a).cross(c - a);  // length = twice the area, direction = the normal
    if (!n2.allFinite()) continue;
    total += n2.norm();
    for (int i = 0; i < 3; ++i) {
      out[i].net += n2[i];
      out[i].absolute += std::abs(n2[i]);
    }
  }
  if (total > 0)
    for (Facing& facing : out) {
      facing.net /= total;
      facing.absolute /= total;
    }
  return out;
}

}  // namespace

double metres_per_unit(const std::string& unit, const std::string& field) {
  for (const UnitInfo& u : known_units)
    if (unit == u.name) return u.metres;
  throw Error("unknown length unit", {.field = field, .value = "'" + unit + "'", .expected = "m, cm, mm or in"});
}

Eigen::Matrix4d file_to_world_matrix(char up, double metres) {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (up == 'y') rotation = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  else if (up != 'z') throw Error("unknown up axis", {.field = "up", .value = std::string(1, up), .expected = "y or z"});
  // Exact zeros and ones: cos(pi/2) is 6e-17, which would leak into every transformed coordinate.
  rotation = rotation.array().round().matrix();
  Eigen::Matrix4d out = Eigen::Matrix4d::Identity();
  out.topLeftCorner<3, 3>() = metres * rotation;
  return out;
}

UpChoice guess_up_axis(const TriangleMesh& mesh, char fallback, const std::string& fallback_source) {
  const std::array<Facing, 3> facing = surface_facing(mesh);
  const Facing& y = facing[1];
  const Facing& z = facing[2];
  const std::string stats = fmt::format(
      "area facing up/down along y: {:.0f}% net {:+.0f}%, along z: {:.0f}% net {:+.0f}%", 100 * y.absolute,
      100 * y.net, 100 * z.absolute, 100 * z.net);
  constexpr double open_surface_net = 0.10;
  constexpr double lead = 1.10;
  for (const auto& [axis, self, other] : {std::tuple{'y', y, z}, std::tuple{'z', z, y}}) {
    if (self.net >= open_surface_net && self.net > std::abs(other.net))
      return {axis, fmt::format("guessed +{}: the surface looks open with a floor seen from above ({})", axis, stats)};
  }
  for (const auto& [axis, self, other] : {std::tuple{'y', y, z}, std::tuple{'z', z, y}}) {
    if (self.absolute > lead * other.absolute)
      return {axis, fmt::format("guessed +{}: most horizontal surface lies across {} ({})", axis, axis, stats)};
  }
  return {fallback, fmt::format("guessed +{} ({}): the surface orientation does not tell ({})", fallback,
                                fallback_source, stats)};
}

UnitChoice choose_unit(double height, double width, const FormatConvention& convention) {
  const std::string own = convention.unit.empty() ? "m" : convention.unit;
  const std::string source = convention.unit.empty() ? "the format has no unit, metres assumed" : convention.unit_source;
  const double own_metres = metres_per_unit(own);
  auto plausible = [](double metres) { return metres >= plausible_min_height_m && metres <= plausible_max_height_m; };

  if (!(height > flat_ratio * width) || !(height > 0))
    return {own, own_metres,
            fmt::format("{}; the scene is too flat ({} by {} units) for its height to tell the unit", source,
                        fmt::format("{:.3g}", height), fmt::format("{:.3g}", width))};
  if (plausible(height * own_metres))
    return {own, own_metres,
            fmt::format("{}; the scene is then {} tall, plausible for human-scale content", source,
                        metres_text(height * own_metres))};

  std::vector<std::string> candidates{"m", "cm", "mm"};
  if (own == "in") candidates.push_back(own);
  std::string best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const std::string& unit : candidates) {
    const double metres = height * metres_per_unit(unit);
    const double cost = std::abs(std::log(metres / typical_height_m));
    if (plausible(metres) && cost < best_cost) {
      best = unit;
      best_cost = cost;
    }
  }
  const std::string range = fmt::format("{:g}-{:g} m", plausible_min_height_m, plausible_max_height_m);
  if (best.empty())
    return {own, own_metres,
            fmt::format("{}; the scene would be {} tall, outside {} under every unit, so the format's unit is kept",
                        source, metres_text(height * own_metres), range)};
  const double metres = metres_per_unit(best);
  return {best, metres,
          fmt::format("{}, but the scene would then be {} tall, outside the {} plausible for human-scale content; "
                      "in {} it is {} tall",
                      source, metres_text(height * own_metres), range, best, metres_text(height * metres))};
}

Normalization choose_normalization(const TriangleMesh& file_mesh, const FormatConvention& convention,
                                   const std::string& unit, const std::string& up) {
  Normalization out;
  if (up == "y" || up == "z") {
    out.up = up[0];
    out.up_reason = "given by the caller (--up " + up + ")";
  } else if (up == "auto") {
    if (convention.up != 0) {
      out.up = convention.up;
      out.up_reason = convention.up_source;
    } else {
      const UpChoice guess = guess_up_axis(file_mesh, convention.usual_up, convention.usual_up_source);
      out.up = guess.up;
      out.up_reason = guess.reason;
    }
  } else {
    throw Error("unknown up axis", {.field = "up", .value = "'" + up + "'", .expected = "y, z or auto"});
  }

  const AxisBox box = bounds(file_mesh);
  const Eigen::Vector3d extent = box.extent();
  const int up_axis = axis_index(out.up);
  const double height = extent[up_axis];
  const double width = std::max(extent[0], extent[up_axis == 1 ? 2 : 1]);
  if (unit == "auto") {
    const UnitChoice choice = choose_unit(height, width, convention);
    out.unit = choice.unit;
    out.metres_per_unit = choice.metres_per_unit;
    out.unit_reason = choice.reason;
  } else {
    out.metres_per_unit = metres_per_unit(unit, "unit");  // throws on anything but a known unit
    out.unit = unit;
    out.unit_reason = fmt::format("given by the caller (--unit {}); the scene is {} tall", unit,
                                  metres_text(height * out.metres_per_unit));
  }
  out.file_to_world = file_to_world_matrix(out.up, out.metres_per_unit);
  return out;
}

void apply(const Normalization& normalization, TriangleMesh& mesh) {
  const Eigen::Matrix4d& m = normalization.file_to_world;
  const Eigen::Matrix3f linear = m.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f offset = m.topRightCorner<3, 1>().cast<float>();
  for (Eigen::Vector3f& p : mesh.positions) p = linear * p + offset;
  // A similarity: the normals turn with its rotation and keep unit length.
  const Eigen::Matrix3f rotation = (m.topLeftCorner<3, 3>() / normalization.metres_per_unit).cast<float>();
  for (Eigen::Vector3f& n : mesh.normals) n = rotation * n;
  if (linear.determinant() < 0)
    for (auto& f : mesh.faces) std::swap(f[1], f[2]);
}

}  // namespace genzi::scene
