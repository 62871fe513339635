#include "genzi/body/standin_refine.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

std::uint64_t edge_key(int a, int b) { return (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b)); }

struct Split {
  int a, b;
  std::vector<std::size_t> faces;
};

// One round: the longest edges first, each face touched at most once, at most `wanted` splits.
std::vector<Split> choose_splits(const SurfaceMesh& mesh, int wanted) {
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> edge_faces;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) edge_faces[edge_key(mesh.faces[f][k], mesh.faces[f][(k + 1) % 3])].push_back(f);
  struct Candidate {
    double length2;
    std::uint64_t key;
  };
  std::vector<Candidate> candidates;
  candidates.reserve(edge_faces.size());
  for (const auto& entry : edge_faces) {
    const int a = int(entry.first >> 32), b = int(entry.first & 0xffffffffu);
    candidates.push_back({(mesh.vertices[std::size_t(a)] - mesh.vertices[std::size_t(b)]).squaredNorm(), entry.first});
  }
  // Ties by key, so the result does not depend on the hash map's order.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return x.length2 != y.length2 ? x.length2 > y.length2 : x.key < y.key;
  });
  std::vector<char> touched(mesh.faces.size(), 0);
  std::vector<Split> splits;
  for (const Candidate& c : candidates) {
    if (int(splits.size()) == wanted) break;
    const std::vector<std::size_t>& incident = edge_faces[c.key];
    if (std::any_of(incident.begin(), incident.end(), [&](std::size_t f) { return touched[f] != 0; })) continue;
    for (std::size_t f : incident) touched[f] = 1;
    splits.push_back({int(c.key >> 32), int(c.key & 0xffffffffu), incident});
  }
  return splits;
}

}  // namespace

void split_to_vertex_count(SurfaceMesh& mesh, int target_vertices,
                           const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& project) {
  require(int(mesh.vertices.size()) <= target_vertices, "the stand-in mesh already has more vertices than asked for",
          {.field = "vertices", .value = std::to_string(mesh.vertices.size()),
           .expected = "<= " + std::to_string(target_vertices)});
  while (int(mesh.vertices.size()) < target_vertices) {
    const std::vector<Split> splits = choose_splits(mesh, target_vertices - int(mesh.vertices.size()));
    require(!splits.empty(), "no edge of the stand-in mesh is left to split", {.field = "faces"});
    for (const Split& split : splits) {
      const int m = int(mesh.vertices.size());
      mesh.vertices.push_back(project(0.5 * (mesh.vertices[std::size_t(split.a)] + mesh.vertices[std::size_t(split.b)])));
      for (std::size_t f : split.faces) {
        std::array<int, 3> face = mesh.faces[f];
        // Rotate so that the edge is (face[0], face[1]) in the face's own winding.
        while (!((face[0] == split.a || face[0] == split.b) && (face[1] == split.a || face[1] == split.b)))
          face = {face[1], face[2], face[0]};
        mesh.faces[f] = {face[0], m, face[2]};
        mesh.faces.push_back({m, face[1], face[2]});
      }
    }
  }
}

}  // namespace genzi::body::standin
