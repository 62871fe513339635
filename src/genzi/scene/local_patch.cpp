#include "genzi/scene/local_patch.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <string>

#include "genzi/core/error.h"
#include "genzi/scene/closest_point_triangle.h"

namespace genzi::scene {
namespace {

constexpr int max_supported_level = 14;  // cell keys hold 14-bit lattice coordinates
constexpr std::int64_t edge_units = std::int64_t(1) << max_supported_level;  // positions along a face edge

std::uint64_t cell_key(std::uint32_t face, std::uint32_t i, std::uint32_t j, bool upright) {
  return (std::uint64_t(face) << 30) | (std::uint64_t(i) << 16) | (std::uint64_t(j) << 2) | (upright ? 1u : 0u);
}

// A mesh face that touches the ball around p.
struct Parent {
  std::uint32_t face;
  std::array<Eigen::Vector3d, 3> v;
  std::array<std::uint32_t, 3> welded;  // vertex ids after welding by exact position
  Eigen::Vector3f normal;
  double area;
  int level;
  std::int64_t n() const { return std::int64_t(1) << level; }
  Eigen::Vector3d at(std::int64_t a, std::int64_t b) const {
    const double s = 1.0 / double(n());
    return v[0] + (v[1] - v[0]) * (double(a) * s) + (v[2] - v[0]) * (double(b) * s);
  }
};

// A cell in lattice coordinates of its parent's level.
struct LatticeCell {
  std::uint32_t i, j;
  bool upright;
  std::array<std::array<std::int64_t, 2>, 3> corners() const {
    const std::int64_t a = i, b = j;
    if (upright) return {{{a, b}, {a + 1, b}, {a, b + 1}}};
    return {{{a + 1, b}, {a, b + 1}, {a + 1, b + 1}}};
  }
};

struct Leaf {
  int parent;  // index into parents
  LatticeCell cell;
  std::array<Eigen::Vector3d, 3> corners;
};

float distance_to_triangle(const Eigen::Vector3f& p, const std::array<Eigen::Vector3d, 3>& t) {
  const Eigen::Vector3f a = t[0].cast<float>(), b = t[1].cast<float>(), c = t[2].cast<float>();
  return (closest_point_on_triangle(p, a, b, c) - p).norm();
}

class Welder {
 public:
  std::uint32_t id(const Eigen::Vector3f& position) {
    std::array<std::uint32_t, 3> bits;
    for (int c = 0; c < 3; ++c) {
      const float value = position[c] + 0.0f;  // -0 and +0 weld together
      std::memcpy(&bits[c], &value, sizeof(float));
    }
    return ids_.try_emplace(bits, std::uint32_t(ids_.size())).first->second;
  }

 private:
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> ids_;
};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // The smaller index stays the root, so roots (and the component order below) do not depend on edge order.
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

std::vector<Parent> faces_touching_ball(const TriangleMesh& mesh, const Eigen::Vector3f& p, const PatchOptions& options,
                                        Welder& welder) {
  std::vector<Parent> parents;
  const float r = options.radius;
  for (std::uint32_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& face = mesh.faces[f];
    const Eigen::Vector3f& a = mesh.positions[face[0]];
    const Eigen::Vector3f& b = mesh.positions[face[1]];
    const Eigen::Vector3f& c = mesh.positions[face[2]];
    const Eigen::Vector3f lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    if (((p - hi).cwiseMax(lo - p).array() > r).any()) continue;  // bounding box farther than r on some axis
    if ((closest_point_on_triangle(p, a, b, c) - p).norm() > r) continue;
    Parent parent;
    parent.face = f;
    parent.v = {a.cast<double>(), b.cast<double>(), c.cast<double>()};
    const Eigen::Vector3d cross = (parent.v[1] - parent.v[0]).cross(parent.v[2] - parent.v[0]);
    parent.area = 0.5 * cross.norm();
    if (!(parent.area > 0.0)) continue;
    parent.normal = cross.normalized().cast<float>();
    parent.welded = {welder.id(a), welder.id(b), welder.id(c)};
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    parent.level = 0;
    while (parent.level < options.max_level && longest / double(std::int64_t(1) << parent.level) > options.max_edge) {
      ++parent.level;
    }
    parents.push_back(parent);
  }
  return parents;
}

// Splits a parent's cell down to the parent's level, dropping every branch that misses the ball; keeps the leaves
// with a corner within the radius (the candidate faces of spec 2.1 step 2).
void collect_candidate_leaves(const Parent& parent, int parent_index, int level, LatticeCell cell,
                              const Eigen::Vector3f& p, float radius, std::vector<Leaf>& out) {
  const std::int64_t scale = std::int64_t(1) << (parent.level - level);  // this level's lattice -> the leaves'
  std::array<Eigen::Vector3d, 3> corners;
  const auto lattice = cell.corners();
  for (int k = 0; k < 3; ++k) corners[k] = parent.at(lattice[k][0] * scale, lattice[k][1] * scale);
  // A little slack so float rounding in the distance never prunes a cell that has a corner inside.
  if (distance_to_triangle(p, corners) > radius * (1.f + 1e-5f) + 1e-6f) return;
  if (level == parent.level) {
    const Eigen::Vector3d pd = p.cast<double>();
    const double r2 = double(radius) * double(radius);
    const bool candidate = std::any_of(corners.begin(), corners.end(),
                                       [&](const Eigen::Vector3d& c) { return (c - pd).squaredNorm() <= r2; });
    if (candidate) out.push_back({parent_index, cell, corners});
    return;
  }
  const std::uint32_t i = 2 * cell.i, j = 2 * cell.j;
  // The four children of midpoint subdivision (three corner cells and the inverted centre, or mirrored).
  const std::array<LatticeCell, 4> split =
      cell.upright ? std::array<LatticeCell, 4>{{{i, j, true}, {i + 1, j, true}, {i, j + 1, true}, {i, j, false}}}
                   : std::array<LatticeCell, 4>{{{i + 1, j, false}, {i, j + 1, false}, {i + 1, j + 1, false}, {i + 1, j + 1, true}}};
  for (const LatticeCell& child : split) collect_candidate_leaves(parent, parent_index, level + 1, child, p, radius, out);
}

// Leaves sharing a lattice edge inside one parent, and leaves whose pieces of a shared parent edge overlap.
void join_adjacent_leaves(const std::vector<Parent>& parents, const std::vector<Leaf>& leaves, UnionFind& components) {
  struct InnerEdge {
    int parent;
    std::int64_t lo, hi;  // lattice vertex ids
    int leaf;
    auto operator<=>(const InnerEdge&) const = default;
  };
  struct BoundaryPiece {
    std::uint64_t edge;   // welded vertex ids of the parent edge, smaller first
    std::int64_t lo, hi;  // the piece along it, in edge_units from the smaller id
    int parent;
    int leaf;
    auto operator<=>(const BoundaryPiece&) const = default;
  };
  std::vector<InnerEdge> inner;
  std::vector<BoundaryPiece> boundary;
  for (int l = 0; l < int(leaves.size()); ++l) {
    const Leaf& leaf = leaves[l];
    const Parent& parent = parents[leaf.parent];
    const std::int64_t n = parent.n();
    const auto c = leaf.cell.corners();
    for (int k = 0; k < 3; ++k) {
      const auto& s = c[k];
      const auto& e = c[(k + 1) % 3];
      // Which parent edge (if any) this cell edge lies on, as (start vertex, end vertex, parameter of s and e).
      int from = -1, to = -1;
      std::int64_t ts = 0, te = 0;
      if (s[1] == 0 && e[1] == 0) {
        from = 0, to = 1, ts = s[0], te = e[0];
      } else if (s[0] == 0 && e[0] == 0) {
        from = 0, to = 2, ts = s[1], te = e[1];
      } else if (s[0] + s[1] == n && e[0] + e[1] == n) {
        from = 1, to = 2, ts = s[1], te = e[1];
      }
      if (from < 0) {
        const std::int64_t vs = s[0] * (n + 1) + s[1], ve = e[0] * (n + 1) + e[1];
        inner.push_back({leaf.parent, std::min(vs, ve), std::max(vs, ve), l});
        continue;
      }
      std::uint32_t wa = parent.welded[from], wb = parent.welded[to];
      if (wa == wb) continue;  // a zero-length edge joins nothing
      const std::int64_t unit = edge_units / n;
      ts *= unit;
      te *= unit;
      if (wa > wb) {
        std::swap(wa, wb);
        ts = edge_units - ts;
        te = edge_units - te;
      }
      boundary.push_back({(std::uint64_t(wa) << 32) | wb, std::min(ts, te), std::max(ts, te), leaf.parent, l});
    }
  }
  std::sort(inner.begin(), inner.end());
  for (std::size_t k = 1; k < inner.size(); ++k) {
    const InnerEdge& a = inner[k - 1];
    const InnerEdge& b = inner[k];
    if (a.parent == b.parent && a.lo == b.lo && a.hi == b.hi) components.join(a.leaf, b.leaf);
  }
  std::sort(boundary.begin(), boundary.end());
  for (std::size_t first = 0; first < boundary.size();) {
    std::size_t last = first;
    while (last < boundary.size() && boundary[last].edge == boundary[first].edge) ++last;
    for (std::size_t a = first; a < last; ++a) {
      for (std::size_t b = a + 1; b < last && boundary[b].lo < boundary[a].hi; ++b) {
        if (boundary[a].parent != boundary[b].parent) components.join(boundary[a].leaf, boundary[b].leaf);
      }
    }
    first = last;
  }
}

// Spec 2.1 step 5 on the subdivided surface: the angle-weighted average, over the faces through q, of each face's
// normal at q (the file's vertex normals interpolated there, or else the winding normal). The angle a face
// subtends at q is its corner angle at a corner, pi on an edge and 2 pi inside.
Eigen::Vector3f vertex_normal_at(const TriangleMesh& mesh, const std::vector<Parent>& parents, const Eigen::Vector3d& q,
                                 const Eigen::Vector3f& fallback) {
  constexpr double on_face = 1e-6;  // m
  constexpr double on_edge = 1e-7;  // barycentric
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Parent& parent : parents) {
    const Eigen::Vector3d e1 = parent.v[1] - parent.v[0], e2 = parent.v[2] - parent.v[0], d = q - parent.v[0];
    const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), denom = d11 * d22 - d12 * d12;
    if (!(denom > 0.0)) continue;
    const double b1 = (d22 * d.dot(e1) - d12 * d.dot(e2)) / denom;
    const double b2 = (d11 * d.dot(e2) - d12 * d.dot(e1)) / denom;
    const std::array<double, 3> bary{1.0 - b1 - b2, b1, b2};
    if (std::any_of(bary.begin(), bary.end(), [](double b) { return b < -on_edge; })) continue;
    if ((parent.v[0] + b1 * e1 + b2 * e2 - q).norm() > on_face) continue;
    double weight = 2.0 * std::numbers::pi;
    const int zeros = int(std::count_if(bary.begin(), bary.end(), [](double b) { return std::abs(b) <= on_edge; }));
    if (zeros == 1) {
      weight = std::numbers::pi;
    } else if (zeros >= 2) {
      const int corner = int(std::max_element(bary.begin(), bary.end()) - bary.begin());
      const Eigen::Vector3d u = parent.v[(corner + 1) % 3] - parent.v[corner];
      const Eigen::Vector3d w = parent.v[(corner + 2) % 3] - parent.v[corner];
      weight = std::atan2(u.cross(w).norm(), u.dot(w));
    }
    Eigen::Vector3d n = parent.normal.cast<double>();
    if (!mesh.normals.empty()) {
      const auto& face = mesh.faces[parent.face];
      Eigen::Vector3d interpolated = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) interpolated += bary[k] * mesh.normals[face[k]].cast<double>();
      if (interpolated.norm() > 1e-12) n = interpolated.normalized();
    }
    sum += weight * n;
  }
  if (!(sum.norm() > 1e-12)) return fallback;
  return sum.normalized().cast<float>();
}

}  // namespace

LocalPatch::LocalPatch(Eigen::Vector3f point, std::vector<PatchCell> cells, Eigen::Vector3f normal,
                       Eigen::Vector3f nearest_vertex)
    : point_(std::move(point)), cells_(std::move(cells)), normal_(std::move(normal)), nearest_vertex_(std::move(nearest_vertex)) {
  for (int k = 0; k < int(cells_.size()); ++k) {
    const PatchCell& cell = cells_[k];
    area_ += cell.area;
    face_levels_[cell.face] = cell.level;
    cell_index_[cell_key(cell.face, cell.i, cell.j, cell.upright)] = k;
  }
}

Eigen::AlignedBox3f LocalPatch::bounds() const {
  Eigen::AlignedBox3f box;
  for (const PatchCell& cell : cells_) {
    for (const auto& c : cell.corners) box.extend(c);
  }
  return box;
}

int LocalPatch::find(std::uint32_t face, float u, float v) const {
  const auto level = face_levels_.find(face);
  if (level == face_levels_.end()) return -1;
  const std::int64_t n = std::int64_t(1) << level->second;
  const double x = std::clamp(double(u), 0.0, 1.0) * double(n);
  const double y = std::clamp(double(v), 0.0, 1.0) * double(n);
  std::int64_t i = std::clamp<std::int64_t>(std::int64_t(std::floor(x)), 0, n - 1);
  std::int64_t j = std::clamp<std::int64_t>(std::int64_t(std::floor(y)), 0, n - 1 - i);
  // On the last diagonal row only upright cells exist; elsewhere the cell's diagonal splits the square.
  const bool upright = i + j == n - 1 || (x - double(i)) + (y - double(j)) < 1.0;
  const auto cell = cell_index_.find(cell_key(face, std::uint32_t(i), std::uint32_t(j), upright));
  return cell == cell_index_.end() ? -1 : cell->second;
}

std::optional<LocalPatch> find_local_patch(const TriangleMesh& mesh, const Eigen::Vector3f& p, const PatchOptions& options) {
  require(options.radius > 0.f, "the patch radius must be positive",
          {.field = "patch_radius", .value = std::to_string(options.radius), .expected = "> 0"});
  require(options.max_edge > 0.f, "the patch subdivision edge length must be positive",
          {.field = "max_edge", .value = std::to_string(options.max_edge), .expected = "> 0"});
  require(options.max_level >= 0 && options.max_level <= max_supported_level, "the patch subdivision level is out of range",
          {.field = "max_level", .value = std::to_string(options.max_level),
           .expected = "0.." + std::to_string(max_supported_level)});

  Welder welder;
  const std::vector<Parent> parents = faces_touching_ball(mesh, p, options, welder);
  std::vector<Leaf> leaves;
  for (int k = 0; k < int(parents.size()); ++k) {
    collect_candidate_leaves(parents[k], k, 0, {0, 0, true}, p, options.radius, leaves);
  }
  if (leaves.empty()) return std::nullopt;

  UnionFind components(leaves.size());
  join_adjacent_leaves(parents, leaves, components);

  // Spec 2.1 step 4: among components of more than one cell, the one whose nearest vertex is closest to p.
  const Eigen::Vector3d pd = p.cast<double>();
  std::vector<int> size(leaves.size(), 0);
  std::vector<double> nearest(leaves.size(), std::numeric_limits<double>::infinity());
  double best_vertex = std::numeric_limits<double>::infinity();
  Eigen::Vector3d nearest_vertex = Eigen::Vector3d::Zero();
  int nearest_leaf = 0;
  for (int l = 0; l < int(leaves.size()); ++l) {
    const int root = components.find(l);
    ++size[root];
    for (const Eigen::Vector3d& c : leaves[l].corners) {
      const double d2 = (c - pd).squaredNorm();
      nearest[root] = std::min(nearest[root], d2);
      if (d2 < best_vertex) best_vertex = d2, nearest_vertex = c, nearest_leaf = l;
    }
  }
  int chosen = -1;
  for (int root = 0; root < int(leaves.size()); ++root) {
    if (size[root] > 1 && (chosen < 0 || nearest[root] < nearest[chosen])) chosen = root;
  }
  if (chosen < 0) return std::nullopt;

  std::vector<PatchCell> cells;
  for (int l = 0; l < int(leaves.size()); ++l) {
    if (components.find(l) != chosen) continue;
    const Leaf& leaf = leaves[l];
    const Parent& parent = parents[leaf.parent];
    PatchCell cell;
    cell.face = parent.face;
    cell.level = std::uint8_t(parent.level);
    cell.upright = leaf.cell.upright;
    cell.i = leaf.cell.i;
    cell.j = leaf.cell.j;
    for (int k = 0; k < 3; ++k) cell.corners[k] = leaf.corners[k].cast<float>();
    cell.normal = parent.normal;
    cell.area = parent.area / double(parent.n() * parent.n());
    cells.push_back(cell);
  }
  const Eigen::Vector3f normal =
      vertex_normal_at(mesh, parents, nearest_vertex, parents[leaves[nearest_leaf].parent].normal);
  return LocalPatch(p, std::move(cells), normal, nearest_vertex.cast<float>());
}

}  // namespace genzi::scene
