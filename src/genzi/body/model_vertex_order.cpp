#include "genzi/body/model_vertex_order.h"

#include <algorithm>
#include <set>
#include <string>

#include "genzi/core/error.h"

namespace genzi::body {
namespace {

const NdArray& member(const NpzArchive& model, const std::string& key) {
  const auto it = model.find(key);
  require(it != model.end(), "the body model has no array '" + key + "'", {.field = key, .expected = "the SMPL-X npz layout"});
  return it->second;
}

void require_ids_below(const std::vector<std::int64_t>& ids, std::int64_t limit, const char* field) {
  for (const std::int64_t id : ids)
    require(id >= 0 && id < limit, "a vertex id is out of range",
            {.field = field, .value = std::to_string(id), .expected = "0 .. " + std::to_string(limit - 1)});
}

// Rows (the first dimension) of a per-vertex array, in the new order.
NdArray reorder_rows(const NdArray& array, const std::vector<std::int64_t>& order) {
  const std::vector<float> values = array.to_floats();
  const std::size_t width = std::size_t(array.numel()) / order.size();
  std::vector<float> out(values.size());
  for (std::size_t v = 0; v < order.size(); ++v)
    std::copy_n(values.begin() + std::ptrdiff_t(std::size_t(order[v]) * width), width,
                out.begin() + std::ptrdiff_t(v * width));
  return NdArray::from_floats(array.shape, out);
}

// Vertex ids renumbered through new_of_old, in the array's own dtype.
NdArray renumber(const NdArray& array, const std::vector<std::int64_t>& new_of_old, const char* field) {
  std::vector<std::int64_t> ids = array.to_ints();
  require_ids_below(ids, std::int64_t(new_of_old.size()), field);
  for (std::int64_t& id : ids) id = new_of_old[std::size_t(id)];
  return NdArray::from_ints(array.shape, ids, array.dtype);
}

}  // namespace

NpzArchive reorder_vertices(const NpzArchive& model, const std::vector<std::int64_t>& order) {
  const std::int64_t num_vertices = member(model, "v_template").shape.at(0);
  require(std::int64_t(order.size()) == num_vertices, "the vertex order must name every vertex once",
          {.field = "order", .value = std::to_string(order.size()), .expected = std::to_string(num_vertices) + " ids"});
  require_ids_below(order, num_vertices, "order");
  std::vector<std::int64_t> new_of_old(order.size(), -1);
  for (std::size_t v = 0; v < order.size(); ++v) {
    require(new_of_old[std::size_t(order[v])] < 0, "the vertex order names a vertex twice",
            {.field = "order", .value = std::to_string(order[v]), .expected = "a permutation"});
    new_of_old[std::size_t(order[v])] = std::int64_t(v);
  }

  NpzArchive out = model;
  for (const char* key : {"v_template", "shapedirs", "posedirs", "weights"}) {
    const NdArray& array = member(model, key);
    require(!array.shape.empty() && array.shape[0] == num_vertices, std::string(key) + " must have one row per vertex",
            {.field = key, .expected = "first dimension " + std::to_string(num_vertices)});
    out[key] = reorder_rows(array, order);
  }
  const NdArray& regressor = member(model, "J_regressor");
  require(regressor.shape.size() == 2 && regressor.shape[1] == num_vertices, "J_regressor must be (J, V)",
          {.field = "J_regressor"});
  const std::vector<float> values = regressor.to_floats();
  std::vector<float> columns(values.size());
  for (std::int64_t j = 0; j < regressor.shape[0]; ++j)
    for (std::int64_t v = 0; v < num_vertices; ++v)
      columns[std::size_t(j * num_vertices + v)] = values[std::size_t(j * num_vertices + order[std::size_t(v)])];
  out["J_regressor"] = NdArray::from_floats(regressor.shape, columns);

  out["f"] = renumber(member(model, "f"), new_of_old, "f");
  if (model.count("genzi_vertex_joint_ids"))
    out["genzi_vertex_joint_ids"] = renumber(model.at("genzi_vertex_joint_ids"), new_of_old, "genzi_vertex_joint_ids");
  return out;
}

std::vector<std::int64_t> order_moving(const std::vector<std::int64_t>& from, const std::vector<std::int64_t>& to,
                                       std::int64_t num_vertices) {
  require(from.size() == to.size(), "the vertices to move and their places differ in number",
          {.field = "to", .value = std::to_string(to.size()), .expected = std::to_string(from.size())});
  require_ids_below(from, num_vertices, "from");
  require_ids_below(to, num_vertices, "to");
  require(std::set<std::int64_t>(from.begin(), from.end()).size() == from.size() &&
              std::set<std::int64_t>(to.begin(), to.end()).size() == to.size(),
          "the vertices to move and their places must each be distinct", {.field = "from, to"});
  const auto size = static_cast<std::size_t>(num_vertices);
  std::vector<std::int64_t> order(size), place(size);
  for (std::int64_t v = 0; v < num_vertices; ++v) order[std::size_t(v)] = place[std::size_t(v)] = v;
  // Each swap fixes one target for good: a later one never touches a placed target, since that place already
  // holds its own vertex, which no later pair names.
  for (std::size_t k = 0; k < from.size(); ++k) {
    const std::int64_t here = place[std::size_t(from[k])], there = to[k];
    const std::int64_t displaced = order[std::size_t(there)];
    order[std::size_t(there)] = from[k];
    order[std::size_t(here)] = displaced;
    place[std::size_t(from[k])] = there;
    place[std::size_t(displaced)] = here;
  }
  return order;
}

}  // namespace genzi::body
