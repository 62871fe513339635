#include "genzi/body/standin_mesher.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <numeric>
#include <unordered_map>

#include "genzi/body/standin_shape.h"
#include "genzi/core/error.h"

namespace genzi::body::standin {
namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;

constexpr int kBlock = 8;  // cells per block edge

// Cell corners are numbered dx + 2 dy + 4 dz; edges 0-3 run along x (at dy + 2 dz), 4-7 along y (at
// dx + 2 dz), 8-11 along z (at dx + 2 dy).
constexpr int kEdgeCorners[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                     {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
// The six faces (x = 0, x = 1, y = 0, y = 1, z = 0, z = 1) as cycles of corners.
constexpr int kFaceCorners[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};

int edge_between(int c0, int c1) {
  const int diff = c0 ^ c1;
  const int c = std::min(c0, c1);
  const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
  if (diff == 1) return dy + 2 * dz;
  if (diff == 2) return 4 + dx + 2 * dz;
  return 8 + dx + 2 * dy;
}

struct UnionFind {
  std::array<int, 12> parent;
  UnionFind() { std::iota(parent.begin(), parent.end(), 0); }
  int find(int e) {
    while (parent[static_cast<std::size_t>(e)] != e) e = parent[static_cast<std::size_t>(e)];
    return e;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// A cell the surface crosses: one vertex per sheet, and for each crossing edge the sheet it belongs to.
struct Cell {
  std::int64_t key = 0;
  std::array<int, 3> index{};
  std::array<signed char, 12> sheet{};  // -1: the edge is not crossed
  std::vector<Vector3d> sheet_points;   // vertex of each sheet
  bool corner0_inside = false;
  int first_vertex = 0;  // global id of sheet 0
};

struct Grid {
  std::vector<double> x;
  std::vector<double> y_body, y_hand, z_body, z_hand;  // same node counts; blended by hand_weight
  std::vector<double> hand_weight;                      // per x node, 0 on the body .. 1 in the hands
  std::array<int, 3> cells{};                           // cells per axis
  Vector3d corner(int i, int j, int k) const {
    const std::size_t a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j), c = static_cast<std::size_t>(k);
    const double w = hand_weight[a];
    return {x[a], y_body[b] + w * (y_hand[b] - y_body[b]), z_body[c] + w * (z_hand[c] - z_body[c])};
  }
  std::int64_t key(int i, int j, int k) const {
    return (static_cast<std::int64_t>(k) * cells[1] + j) * cells[0] + i;
  }
  // The world box around cells [lo, lo + n): each coordinate is monotonic in each node index (away from
  // x = 0, where the hand weight is 0), so the corners bound it.
  AlignedBox3d box(int i, int j, int k, int ni, int nj, int nk) const {
    AlignedBox3d b;
    for (int c = 0; c < 8; ++c) b.extend(corner(i + (c & 1) * ni, j + ((c >> 1) & 1) * nj, k + ((c >> 2) & 1) * nk));
    return b;
  }
};

// Uniform `coarse` nodes over [lo, hi] and, with the same count, nodes refined to `fine` over [a, b]; the
// range grows until the refined nodes outside [a, b] are at most 2.5 coarse apart.
std::pair<std::vector<double>, std::vector<double>> blended_axis(double lo, double hi, double coarse, double a,
                                                                 double b, double fine) {
  for (;;) {
    const int n = static_cast<int>(std::ceil((hi - lo) / coarse));
    hi = lo + n * coarse;
    const int n_fine = static_cast<int>(std::ceil((b - a) / fine));
    const int rest = n - n_fine;
    if (rest >= 2 && ((hi - lo) - (b - a)) / rest <= 2.5 * coarse) {
      std::vector<double> uniform(static_cast<std::size_t>(n) + 1);
      for (int i = 0; i <= n; ++i) uniform[static_cast<std::size_t>(i)] = lo + i * coarse;
      return {uniform, refined_coordinates(lo, hi, n, a, b, fine)};
    }
    lo -= 4 * coarse;
    hi += 4 * coarse;
  }
}

// Sub-blocks of 2^3 cells inside a block whose centre is farther from the surface than the half-diagonal
// (with a margin for the ellipsoid estimate) are skipped: the field is close to 1-Lipschitz.
bool may_cross(const BodyShape::Local& field, const AlignedBox3d& box) {
  return std::abs(field.value(box.center())) <= 1.5 * 0.5 * box.diagonal().norm() + 1e-4;
}

std::vector<Cell> mesh_block(const BodyShape& shape, const Grid& grid, int bi, int bj, int bk) {
  const int i0 = bi * kBlock, j0 = bj * kBlock, k0 = bk * kBlock;
  const int ni = std::min(kBlock, grid.cells[0] - i0), nj = std::min(kBlock, grid.cells[1] - j0),
            nk = std::min(kBlock, grid.cells[2] - k0);
  const AlignedBox3d region = grid.box(i0, j0, k0, ni, nj, nk);
  const BodyShape::Local field = shape.local(region);
  if (field.empty() || !may_cross(field, region)) return {};

  const int si = ni + 1, sj = nj + 1;
  std::vector<double> values(static_cast<std::size_t>(si * sj * (nk + 1)), std::numeric_limits<double>::quiet_NaN());
  auto at = [&](int i, int j, int k) {
    double& v = values[static_cast<std::size_t>((k * sj + j) * si + i)];
    if (std::isnan(v)) v = field.value(grid.corner(i0 + i, j0 + j, k0 + k));
    return v;
  };

  std::vector<Cell> cells;
  constexpr int kSub = 2;
  for (int sk = 0; sk < nk; sk += kSub)
    for (int sj2 = 0; sj2 < nj; sj2 += kSub)
      for (int si2 = 0; si2 < ni; si2 += kSub) {
        const int mi = std::min(kSub, ni - si2), mj = std::min(kSub, nj - sj2), mk = std::min(kSub, nk - sk);
        if (!may_cross(field, grid.box(i0 + si2, j0 + sj2, k0 + sk, mi, mj, mk))) continue;
        for (int k = sk; k < sk + mk; ++k)
          for (int j = sj2; j < sj2 + mj; ++j)
            for (int i = si2; i < si2 + mi; ++i) {
        std::array<double, 8> v;
        std::array<Vector3d, 8> p;
        int inside = 0;
        for (int c = 0; c < 8; ++c) {
          const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
          v[static_cast<std::size_t>(c)] = at(i + dx, j + dy, k + dz);
          p[static_cast<std::size_t>(c)] = grid.corner(i0 + i + dx, j0 + j + dy, k0 + k + dz);
          if (v[static_cast<std::size_t>(c)] < 0) inside |= 1 << c;
        }
        if (inside == 0 || inside == 0xff) continue;
        auto in = [&](int c) { return (inside >> c) & 1; };

        Cell cell;
        cell.index = {i0 + i, j0 + j, k0 + k};
        cell.key = grid.key(i0 + i, j0 + j, k0 + k);
        cell.corner0_inside = in(0);
        std::array<bool, 12> crossed{};
        for (int e = 0; e < 12; ++e) crossed[static_cast<std::size_t>(e)] = in(kEdgeCorners[e][0]) != in(kEdgeCorners[e][1]);

        // Sheets: crossed edges joined across each face. A face with four crossings is split by the sign
        // at its centre: the corners of that sign connect through it, the others are cut off singly.
        UnionFind sheets;
        for (const auto& face : kFaceCorners) {
          std::array<int, 4> edges;
          int count = 0;
          for (int n = 0; n < 4; ++n) {
            edges[static_cast<std::size_t>(n)] = edge_between(face[n], face[(n + 1) % 4]);
            count += crossed[static_cast<std::size_t>(edges[static_cast<std::size_t>(n)])];
          }
          if (count == 2) {
            int first = -1;
            for (const int e : edges)
              if (crossed[static_cast<std::size_t>(e)]) {
                if (first < 0)
                  first = e;
                else
                  sheets.join(first, e);
              }
          } else if (count == 4) {
            Vector3d centre = Vector3d::Zero();
            for (int n = 0; n < 4; ++n) centre += 0.25 * p[static_cast<std::size_t>(face[n])];
            const int centre_inside = field.value(centre) < 0;
            for (int n = 0; n < 4; ++n)  // pair the two edges around each corner of the other sign
              if (in(face[n]) != centre_inside)
                sheets.join(edges[static_cast<std::size_t>((n + 3) % 4)], edges[static_cast<std::size_t>(n)]);
          }
        }
        cell.sheet.fill(-1);
        std::array<int, 12> root_sheet;
        root_sheet.fill(-1);
        std::vector<int> sheet_count;
        for (int e = 0; e < 12; ++e) {
          if (!crossed[static_cast<std::size_t>(e)]) continue;
          const int root = sheets.find(e);
          if (root_sheet[static_cast<std::size_t>(root)] < 0) {
            root_sheet[static_cast<std::size_t>(root)] = static_cast<int>(cell.sheet_points.size());
            cell.sheet_points.push_back(Vector3d::Zero());
            sheet_count.push_back(0);
          }
          const int s = root_sheet[static_cast<std::size_t>(root)];
          cell.sheet[static_cast<std::size_t>(e)] = static_cast<signed char>(s);
          const int a = kEdgeCorners[e][0], b = kEdgeCorners[e][1];
          const double t = v[static_cast<std::size_t>(a)] / (v[static_cast<std::size_t>(a)] - v[static_cast<std::size_t>(b)]);
          cell.sheet_points[static_cast<std::size_t>(s)] +=
              p[static_cast<std::size_t>(a)] + t * (p[static_cast<std::size_t>(b)] - p[static_cast<std::size_t>(a)]);
          ++sheet_count[static_cast<std::size_t>(s)];
        }
        for (std::size_t s = 0; s < cell.sheet_points.size(); ++s) cell.sheet_points[s] /= sheet_count[s];
        cells.push_back(std::move(cell));
            }
      }
  return cells;
}

}  // namespace

std::vector<double> axis_coordinates(double lo, double hi, const AxisSpacing& spacing) {
  require(spacing.fine > 0 && spacing.coarse >= spacing.fine, "grid spacing must satisfy 0 < fine <= coarse");
  std::vector<double> coords{lo};
  double x = lo;
  while (x < hi) {
    double h = spacing.coarse;
    for (const auto& [a, b] : spacing.fine_intervals) {
      const double distance = std::max({a - x, x - b, 0.0});
      h = std::min(h, spacing.fine + spacing.grading * distance);
    }
    x += h;
    coords.push_back(x);
  }
  return coords;
}

std::vector<double> refined_coordinates(double lo, double hi, int n, double a, double b, double fine) {
  const int n_fine = std::max(1, static_cast<int>(std::ceil((b - a) / fine)));
  const int rest = n - n_fine;
  require(rest >= 2 && a > lo && b < hi, "refined grid axis: the fine range does not fit");
  const int below = std::clamp(static_cast<int>(std::lround(rest * (a - lo) / ((a - lo) + (hi - b)))), 1, rest - 1);
  const int above = rest - below;
  std::vector<double> coords;
  for (int i = 0; i < below; ++i) coords.push_back(lo + (a - lo) * i / below);
  for (int i = 0; i < n_fine; ++i) coords.push_back(a + (b - a) * i / n_fine);
  for (int i = 0; i <= above; ++i) coords.push_back(b + (hi - b) * i / above);
  return coords;
}

GridSpec standin_grid(const BodyShape& shape) {
  GridSpec grid;
  grid.box = shape.bounds();
  grid.box.min() -= Vector3d::Constant(0.02);
  grid.box.max() += Vector3d::Constant(0.02);
  return grid;
}

SurfaceMesh mesh_surface(const BodyShape& shape, const GridSpec& spec) {
  Grid grid;
  const double x_end = std::max(-spec.box.min().x(), spec.box.max().x());
  grid.x = axis_coordinates(spec.box.min().x(), spec.box.max().x(),
                            {spec.coarse, spec.fine_x, {{-x_end, -spec.hand_x}, {spec.hand_x, x_end}}, 0.3});
  std::tie(grid.y_body, grid.y_hand) = blended_axis(spec.box.min().y(), spec.box.max().y(), spec.coarse,
                                                    spec.hand_y.first, spec.hand_y.second, spec.fine_y);
  std::tie(grid.z_body, grid.z_hand) = blended_axis(spec.box.min().z(), spec.box.max().z(), spec.coarse,
                                                    spec.hand_z.first, spec.hand_z.second, spec.fine_z);
  for (const double x : grid.x) {
    const double t = std::clamp((std::abs(x) - (spec.hand_x - spec.blend)) / spec.blend, 0.0, 1.0);
    grid.hand_weight.push_back(t * t * (3 - 2 * t));
  }
  grid.cells = {static_cast<int>(grid.x.size()) - 1, static_cast<int>(grid.y_body.size()) - 1,
                static_cast<int>(grid.z_body.size()) - 1};
  const int bx = (grid.cells[0] + kBlock - 1) / kBlock, by = (grid.cells[1] + kBlock - 1) / kBlock,
            bz = (grid.cells[2] + kBlock - 1) / kBlock;
  const int blocks = bx * by * bz;
  std::vector<std::vector<Cell>> per_block(static_cast<std::size_t>(blocks));
  tbb::parallel_for(0, blocks, [&](int b) {
    per_block[static_cast<std::size_t>(b)] = mesh_block(shape, grid, b % bx, (b / bx) % by, b / (bx * by));
  });

  // Vertices in block order, so the mesh does not depend on the thread schedule.
  SurfaceMesh mesh;
  std::unordered_map<std::int64_t, const Cell*> by_key;
  for (auto& cells : per_block)
    for (Cell& cell : cells) {
      cell.first_vertex = static_cast<int>(mesh.vertices.size());
      mesh.vertices.insert(mesh.vertices.end(), cell.sheet_points.begin(), cell.sheet_points.end());
      by_key.emplace(cell.key, &cell);
    }

  auto vertex_of = [&](int i, int j, int k, int edge) {
    const auto found = by_key.find(grid.key(i, j, k));
    require(found != by_key.end(), "stand-in mesher: a crossed edge's neighbour cell was not sampled");
    const Cell& cell = *found->second;
    const int sheet = cell.sheet[static_cast<std::size_t>(edge)];
    require(sheet >= 0, "stand-in mesher: neighbour cells disagree about a crossing");
    return cell.first_vertex + sheet;
  };
  // The four cells around the edge leaving corner 0 along each axis, counter-clockwise seen from the
  // positive end of that axis, as offsets (a, b) below the corner in the two other axes.
  constexpr int kAround[4][2] = {{1, 1}, {0, 1}, {0, 0}, {1, 0}};
  constexpr int kAroundY[4][2] = {{1, 1}, {1, 0}, {0, 0}, {0, 1}};  // (x, z) offsets for y edges
  for (const auto& cells : per_block)
    for (const Cell& cell : cells) {
      const auto [i, j, k] = cell.index;
      for (int axis = 0; axis < 3; ++axis) {
        const int edge = axis * 4;  // the edge leaving corner 0 along this axis
        if (cell.sheet[static_cast<std::size_t>(edge)] < 0) continue;
        std::array<int, 4> quad;
        for (int n = 0; n < 4; ++n) {
          if (axis == 0) {
            const int a = kAround[n][0], b = kAround[n][1];
            quad[static_cast<std::size_t>(n)] = vertex_of(i, j - a, k - b, a + 2 * b);
          } else if (axis == 1) {
            const int a = kAroundY[n][0], b = kAroundY[n][1];
            quad[static_cast<std::size_t>(n)] = vertex_of(i - a, j, k - b, 4 + a + 2 * b);
          } else {
            const int a = kAround[n][0], b = kAround[n][1];
            quad[static_cast<std::size_t>(n)] = vertex_of(i - a, j - b, k, 8 + a + 2 * b);
          }
        }
        // Counter-clockwise seen from +axis is outward when the inside is at the low end.
        if (!cell.corner0_inside) std::swap(quad[1], quad[3]);
        const auto& P = mesh.vertices;
        const double d02 = (P[static_cast<std::size_t>(quad[0])] - P[static_cast<std::size_t>(quad[2])]).squaredNorm();
        const double d13 = (P[static_cast<std::size_t>(quad[1])] - P[static_cast<std::size_t>(quad[3])]).squaredNorm();
        if (d02 <= d13) {
          mesh.faces.push_back({quad[0], quad[1], quad[2]});
          mesh.faces.push_back({quad[0], quad[2], quad[3]});
        } else {
          mesh.faces.push_back({quad[1], quad[2], quad[3]});
          mesh.faces.push_back({quad[1], quad[3], quad[0]});
        }
      }
    }
  return mesh;
}

}  // namespace genzi::body::standin
