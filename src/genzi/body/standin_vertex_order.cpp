#include "genzi/body/standin_vertex_order.h"

#include <numeric>
#include <set>
#include <string>

#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

void require_ids_below(const std::vector<int>& ids, int limit, const char* field) {
  for (const int id : ids)
    require(id >= 0 && id < limit, "a vertex id is out of range",
            {.field = field, .value = std::to_string(id), .expected = "0 .. " + std::to_string(limit - 1)});
}

}  // namespace

std::vector<int> order_moving(const std::vector<int>& from, const std::vector<int>& to, int num_vertices) {
  require(from.size() == to.size(), "the vertices to move and their places differ in number",
          {.field = "to", .value = std::to_string(to.size()), .expected = std::to_string(from.size())});
  require_ids_below(from, num_vertices, "from");
  require_ids_below(to, num_vertices, "to");
  require(std::set<int>(from.begin(), from.end()).size() == from.size() &&
              std::set<int>(to.begin(), to.end()).size() == to.size(),
          "the vertices to move and their places must each be distinct", {.field = "from, to"});
  const auto size = static_cast<std::size_t>(num_vertices);
  std::vector<int> order(size);
  std::iota(order.begin(), order.end(), 0);
  std::vector<int> place = order;
  // Each swap fixes one target for good: a later one never touches a placed target, since that place already
  // holds its own vertex, which no later pair names.
  for (std::size_t k = 0; k < from.size(); ++k) {
    const int here = place[std::size_t(from[k])], there = to[k];
    const int displaced = order[std::size_t(there)];
    order[std::size_t(there)] = from[k];
    order[std::size_t(here)] = displaced;
    place[std::size_t(from[k])] = there;
    place[std::size_t(displaced)] = here;
  }
  return order;
}

void reorder_vertices(SurfaceMesh& mesh, const std::vector<int>& order) {
  const int num_vertices = int(mesh.vertices.size());
  require(int(order.size()) == num_vertices, "the vertex order must name every vertex once",
          {.field = "order", .value = std::to_string(order.size()), .expected = std::to_string(num_vertices) + " ids"});
  require_ids_below(order, num_vertices, "order");
  std::vector<int> new_of_old(order.size(), -1);
  for (std::size_t v = 0; v < order.size(); ++v) {
    require(new_of_old[std::size_t(order[v])] < 0, "the vertex order names a vertex twice",
            {.field = "order", .value = std::to_string(order[v]), .expected = "a permutation"});
    new_of_old[std::size_t(order[v])] = int(v);
  }
  std::vector<Eigen::Vector3d> vertices(order.size());
  for (std::size_t v = 0; v < order.size(); ++v) vertices[v] = mesh.vertices[std::size_t(order[v])];
  mesh.vertices = std::move(vertices);
  for (auto& face : mesh.faces)
    for (int& corner : face) corner = new_of_old[std::size_t(corner)];
}

std::vector<int> reordered(const std::vector<int>& values, const std::vector<int>& order) {
  std::vector<int> out(order.size());
  for (std::size_t v = 0; v < order.size(); ++v) out[v] = values.at(std::size_t(order[v]));
  return out;
}

}  // namespace genzi::body::standin
