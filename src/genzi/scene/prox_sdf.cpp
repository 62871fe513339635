#include "genzi/scene/prox_sdf.h"

#include <nlohmann/json.hpp>

#include <array>
#include <string>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/npy.h"

namespace genzi::scene {
namespace {

std::filesystem::path npy_path_for(const std::filesystem::path& json_path) {
  return json_path.parent_path() / (json_path.stem().string() + "_sdf.npy");
}

std::array<double, 3> read_vector(const nlohmann::json& doc, const char* key, const std::string& file) {
  if (!doc.contains(key)) throw Error("missing key", {.file = file, .field = key, .expected = "[x, y, z]"});
  const nlohmann::json& value = doc[key];
  if (!value.is_array() || value.size() != 3) {
    throw Error("wrong value", {.file = file, .field = key, .value = value.dump(), .expected = "[x, y, z]"});
  }
  std::array<double, 3> out;
  for (int a = 0; a < 3; ++a) {
    if (!value[a].is_number()) {
      throw Error("not a number", {.file = file, .field = std::string(key) + "[" + std::to_string(a) + "]",
                                   .value = value[a].dump(), .expected = "a number"});
    }
    out[a] = value[a].get<double>();
  }
  return out;
}

std::array<int, 3> read_dims(const nlohmann::json& doc, const std::string& file) {
  if (!doc.contains("dim")) throw Error("missing key", {.file = file, .field = "dim", .expected = "D or [dx, dy, dz]"});
  const nlohmann::json& value = doc["dim"];
  auto one = [&](const nlohmann::json& v) {
    if (!v.is_number_integer() || v.get<std::int64_t>() < 2 || v.get<std::int64_t>() > (1 << 20)) {
      throw Error("wrong value", {.file = file, .field = "dim", .value = value.dump(),
                                  .expected = "an integer >= 2, or a list of three"});
    }
    return static_cast<int>(v.get<std::int64_t>());
  };
  if (value.is_array()) {
    if (value.size() != 3) {
      throw Error("wrong value", {.file = file, .field = "dim", .value = value.dump(), .expected = "[dx, dy, dz]"});
    }
    return {one(value[0]), one(value[1]), one(value[2])};
  }
  const int d = one(value);
  return {d, d, d};
}

// "(a, b, c)", appended piece by piece (GCC 12 warns falsely on "literal" + std::string temporaries).
std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) out += ", ";
    out += std::to_string(shape[i]);
  }
  out += ")";
  return out;
}

}  // namespace

void write_prox_sdf(const std::filesystem::path& dir, const std::string& name, const SdfGrid& grid) {
  validate(grid, (dir / name).string());
  const NdArray array = NdArray::from_floats({grid.dim_x, grid.dim_y, grid.dim_z}, grid.values);
  write_npy(dir / (name + "_sdf.npy"), array);
  nlohmann::json doc;
  if (grid.dim_x == grid.dim_y && grid.dim_y == grid.dim_z) {
    doc["dim"] = grid.dim_x;
  } else {
    doc["dim"] = {grid.dim_x, grid.dim_y, grid.dim_z};
  }
  doc["min"] = {grid.min.x(), grid.min.y(), grid.min.z()};
  doc["max"] = {grid.max.x(), grid.max.y(), grid.max.z()};
  write_file_atomically(dir / (name + ".json"), doc.dump(2) + "\n");
}

SdfGrid read_prox_sdf(const std::filesystem::path& json_path, const ProxReadOptions& options) {
  const std::string file = json_path.string();
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(read_file(json_path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("invalid JSON: ") + e.what(), {.file = file});
  }
  if (!doc.is_object()) throw Error("not a JSON object", {.file = file, .expected = "{\"dim\", \"min\", \"max\"}"});
  const std::array<double, 3> min = read_vector(doc, "min", file);
  const std::array<double, 3> max = read_vector(doc, "max", file);
  const std::array<int, 3> dims = read_dims(doc, file);

  SdfGrid grid;
  grid.dim_x = dims[0];
  grid.dim_y = dims[1];
  grid.dim_z = dims[2];
  for (int a = 0; a < 3; ++a) {
    grid.min[a] = min[a];
    grid.max[a] = max[a];
    if (!options.align_corners) {
      const double half_cell = 0.5 * (max[a] - min[a]) / dims[a];
      grid.min[a] += half_cell;
      grid.max[a] -= half_cell;
    }
  }

  const std::filesystem::path npy_path = npy_path_for(json_path);
  if (!std::filesystem::exists(npy_path)) {
    throw Error("the SDF values file is missing", {.file = npy_path.string(), .expected = "beside " + file});
  }
  const NdArray array = read_npy(npy_path);
  if (array.dtype != DType::f32 && array.dtype != DType::f64) {
    throw Error("SDF values must be floating point",
                {.file = npy_path.string(), .field = "dtype", .value = dtype_name(array.dtype), .expected = "f32"});
  }
  const std::vector<std::int64_t> expected_shape = {dims[0], dims[1], dims[2]};
  const bool flat = array.shape.size() == 1 && array.numel() == static_cast<std::int64_t>(grid.num_voxels());
  if (array.shape != expected_shape && !flat) {
    throw Error("the SDF array shape does not match dim in " + file,
                {.file = npy_path.string(), .field = "shape", .value = shape_text(array.shape),
                 .expected = shape_text(expected_shape)});
  }
  grid.values = array.to_floats();
  validate(grid, file);
  return grid;
}

}  // namespace genzi::scene
