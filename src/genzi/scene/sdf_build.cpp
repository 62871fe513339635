#include "genzi/scene/sdf_build.h"

#include <sys/resource.h>
#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/core/progress.h"
#include "genzi/scene/closest_point_triangle.h"
#include "genzi/scene/line_crossings.h"

namespace genzi::scene {
namespace {

using Eigen::Vector3f;

// Phase timings (wall and process CPU), logged at debug level.
class Stopwatch {
 public:
  void lap(const char* phase) {
    const auto now = std::chrono::steady_clock::now();
    const double cpu = cpu_seconds();
    char line[160];
    std::snprintf(line, sizeof line, "sdf: %s %.3f s wall, %.3f s cpu", phase,
                  std::chrono::duration<double>(now - last_).count(), cpu - last_cpu_);
    log::debug(line);
    last_ = now;
    last_cpu_ = cpu;
  }

 private:
  static double cpu_seconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  double last_cpu_ = cpu_seconds();
};

constexpr float infinity = std::numeric_limits<float>::infinity();
constexpr int band_voxels = 3;
constexpr int brick = 8;
constexpr int full_rounds = 2;
constexpr std::size_t max_nodes = std::size_t{256} << 20;
// Sign lines run this fraction of a voxel off the nodes (different per axis, so no line lies on a diagonal of
// an axis-aligned face through nodes either).
const Eigen::Vector3d sign_jitter_fraction(1.37e-4, 2.91e-4, 2.13e-4);

struct Grid {
  std::array<int, 3> n;
  std::array<std::size_t, 3> stride;
  std::array<std::vector<float>, 3> coordinate;  // node coordinates per axis (world, float)
  std::size_t size() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  Vector3f node(int i, int j, int k) const { return {coordinate[0][i], coordinate[1][j], coordinate[2][k]}; }
};

// Per node: the distance and the triangle it was measured to (geometry << 32 | face, or no_triangle).
constexpr std::uint64_t no_triangle = ~std::uint64_t{0};
using Triangle = std::array<Vector3f, 3>;
struct Field {
  std::vector<float> distance;
  std::vector<std::uint64_t> triangle;
  // Propagation looks triangles up millions of times; one contiguous copy of their corners per geometry turns
  // four scattered reads (face, three positions) into one. Filled by gather_triangles before propagating.
  std::vector<std::vector<Triangle>> corners;  // [geometry][face]

  void set(std::size_t v, const ClosestPoint& q) {
    distance[v] = q.distance;
    triangle[v] = (std::uint64_t{q.geometry} << 32) | q.face;
  }
  float distance_to(std::uint64_t t, const Vector3f& p) const {
    const Triangle& c = corners[t >> 32][static_cast<std::uint32_t>(t)];
    return (closest_point_on_triangle(p, c[0], c[1], c[2]) - p).norm();
  }
  void gather_triangles(const RayIndex& index) {
    std::vector<std::uint8_t> used;
    for (std::uint64_t t : triangle) {
      if (t == no_triangle) continue;
      const std::size_t g = t >> 32;
      if (g >= used.size()) used.resize(g + 1, 0);
      used[g] = 1;
    }
    corners.resize(std::max(corners.size(), used.size()));
    for (std::size_t g = 0; g < used.size(); ++g) {
      if (!used[g] || !corners[g].empty()) continue;
      const TriangleMesh& mesh = index.mesh(static_cast<std::uint32_t>(g));
      corners[g].resize(mesh.faces.size());
      for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        for (int c = 0; c < 3; ++c) corners[g][f][c] = mesh.positions[mesh.faces[f][c]];
      }
    }
  }
};

// Nodes whose closest surface point is within the band get it exactly; bricks with no surface near them are
// skipped with a single query.
void exact_band(const RayIndex& index, const Grid& grid, float band, Field& field) {
  const int bricks[3] = {(grid.n[0] + brick - 1) / brick, (grid.n[1] + brick - 1) / brick,
                         (grid.n[2] + brick - 1) / brick};
  Progress progress("sdf: distances near the surface", bricks[0]);
  for (int bx = 0; bx < bricks[0]; ++bx) {
    tbb::parallel_for(tbb::blocked_range2d<int>(0, bricks[1], 0, bricks[2]), [&](const tbb::blocked_range2d<int>& r) {
      for (int by = r.rows().begin(); by != r.rows().end(); ++by) {
        for (int bz = r.cols().begin(); bz != r.cols().end(); ++bz) {
          const int lo[3] = {bx * brick, by * brick, bz * brick};
          const int hi[3] = {std::min(lo[0] + brick, grid.n[0]) - 1, std::min(lo[1] + brick, grid.n[1]) - 1,
                             std::min(lo[2] + brick, grid.n[2]) - 1};
          const Vector3f a = grid.node(lo[0], lo[1], lo[2]);
          const Vector3f b = grid.node(hi[0], hi[1], hi[2]);
          if (!index.closest_point(0.5f * (a + b), band + 0.5f * (b - a).norm()).found()) continue;
          for (int i = lo[0]; i <= hi[0]; ++i) {
            for (int j = lo[1]; j <= hi[1]; ++j) {
              for (int k = lo[2]; k <= hi[2]; ++k) {
                const ClosestPoint q = index.closest_point(grid.node(i, j, k), band);
                if (!q.found()) continue;
                field.set(i * grid.stride[0] + j * grid.stride[1] + k, q);
              }
            }
          }
        }
      }
    });
    progress.advance();
  }
}

// A node takes its neighbour's triangle when that triangle is closer to it. Comparing exact triangle distances
// (not distances to the neighbour's closest point) keeps flat and faceted surfaces exact far from the band.
inline void offer(Field& field, std::size_t to, std::size_t from, const Vector3f& node) {
  const std::uint64_t t = field.triangle[from];
  if (t == no_triangle || t == field.triangle[to]) return;
  const float d = field.distance_to(t, node);
  if (d < field.distance[to]) {
    field.distance[to] = d;
    field.triangle[to] = t;
  }
}

// Node indices per axis: every node, or every step-th one plus the last (a coarse sub-grid of the nodes).
using Picks = std::array<std::vector<int>, 3>;
Picks every(const Grid& grid, int step) {
  Picks picks;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < grid.n[a]; i += step) picks[a].push_back(i);
    if (picks[a].back() != grid.n[a] - 1) picks[a].push_back(grid.n[a] - 1);
  }
  return picks;
}

// One round of closest-triangle propagation over the picked nodes: forward and backward along x, then y, then
// z. A sweep along x offers each node the triangles of the 3 x 3 picked nodes in the slab before it (that slab
// is finished, so the slabs' rows run in parallel); along y the 3 nodes of the row before it in the same x
// slab; along z the node before it. The diagonal offers let a triangle travel along oblique directions, which
// axis-only offers approximate badly near curved surfaces. Along x and y the line index runs in the outer loop
// so the inner loop walks contiguous memory; z lines are contiguous already. Band nodes are exact and skipped.
void propagate(const Grid& grid, Field& field, const Picks& picks, float band) {
  const std::size_t sx = grid.stride[0], sy = grid.stride[1];
  const auto& pi = picks[0];
  const auto& pj = picks[1];
  const auto& pk = picks[2];
  const int ni = static_cast<int>(pi.size()), nj = static_cast<int>(pj.size()), nk = static_cast<int>(pk.size());
  // x: parallel over (j, k), sequential over i.
  tbb::parallel_for(tbb::blocked_range2d<int>(0, nj, 8, 0, nk, 64), [&](const tbb::blocked_range2d<int>& r) {
    for (int pass = 0; pass < 2; ++pass) {
      for (int step = 1; step < ni; ++step) {
        const int i = pi[pass == 0 ? step : ni - 1 - step];
        const int from_i = pi[pass == 0 ? step - 1 : ni - step];
        for (int b = r.rows().begin(); b != r.rows().end(); ++b) {
          for (int c = r.cols().begin(); c != r.cols().end(); ++c) {
            const int j = pj[b], k = pk[c];
            const std::size_t to = i * sx + j * sy + k;
            if (field.distance[to] <= band) continue;
            const Vector3f node = grid.node(i, j, k);
            // Neighbouring nodes mostly share triangles: each distinct one is measured once.
            std::uint64_t tried[9];
            int num_tried = 0;
            for (int db = std::max(b - 1, 0); db <= std::min(b + 1, nj - 1); ++db) {
              for (int dc = std::max(c - 1, 0); dc <= std::min(c + 1, nk - 1); ++dc) {
                const std::size_t from = from_i * sx + pj[db] * sy + pk[dc];
                const std::uint64_t t = field.triangle[from];
                if (std::find(tried, tried + num_tried, t) != tried + num_tried) continue;
                tried[num_tried++] = t;
                offer(field, to, from, node);
              }
            }
          }
        }
      }
    }
  });
  // y: parallel over (i, k), sequential over j.
  tbb::parallel_for(tbb::blocked_range<int>(0, ni), [&](const tbb::blocked_range<int>& r) {
    for (int a = r.begin(); a != r.end(); ++a) {
      const int i = pi[a];
      for (int pass = 0; pass < 2; ++pass) {
        for (int step = 1; step < nj; ++step) {
          const int j = pj[pass == 0 ? step : nj - 1 - step];
          const int from_j = pj[pass == 0 ? step - 1 : nj - step];
          for (int c = 0; c < nk; ++c) {
            const std::size_t to = i * sx + j * sy + pk[c];
            if (field.distance[to] <= band) continue;
            const Vector3f node = grid.node(i, j, pk[c]);
            for (int dc = std::max(c - 1, 0); dc <= std::min(c + 1, nk - 1); ++dc) {
              offer(field, to, i * sx + from_j * sy + pk[dc], node);
            }
          }
        }
      }
    }
  });
  // z: parallel over (i, j), sequential over k.
  tbb::parallel_for(tbb::blocked_range2d<int>(0, ni, 1, 0, nj, 16), [&](const tbb::blocked_range2d<int>& r) {
    for (int a = r.rows().begin(); a != r.rows().end(); ++a) {
      for (int b = r.cols().begin(); b != r.cols().end(); ++b) {
        const int i = pi[a], j = pj[b];
        const std::size_t line = i * sx + j * sy;
        auto offer_far = [&](int c, int from) {
          if (field.distance[line + pk[c]] > band) offer(field, line + pk[c], line + pk[from], grid.node(i, j, pk[c]));
        };
        for (int c = 1; c < nk; ++c) offer_far(c, c - 1);
        for (int c = nk - 2; c >= 0; --c) offer_far(c, c + 1);
      }
    }
  });
}

// Exact distances at the picked nodes outside the band, each query bounded by the value they already have
// (infinity at first: then the query is unbounded).
void exact_seeds(const RayIndex& index, const Grid& grid, const Picks& picks, float band, Field& field) {
  tbb::parallel_for(tbb::blocked_range2d<std::size_t>(0, picks[0].size(), 0, picks[1].size()),
                    [&](const tbb::blocked_range2d<std::size_t>& r) {
                      for (std::size_t a = r.rows().begin(); a != r.rows().end(); ++a) {
                        for (std::size_t b = r.cols().begin(); b != r.cols().end(); ++b) {
                          for (int k : picks[2]) {
                            const int i = picks[0][a], j = picks[1][b];
                            const std::size_t v = i * grid.stride[0] + j * grid.stride[1] + k;
                            if (field.distance[v] <= band) continue;
                            const ClosestPoint q = index.closest_point(grid.node(i, j, k), field.distance[v]);
                            if (q.found() && q.distance < field.distance[v]) field.set(v, q);
                          }
                        }
                      }
                    });
}

// Sign lines: for axis a, one line per node row, from reach before the first node to reach after the last,
// offset by the jitter in the other two axes. Node t of the row then sits at s = reach + jitter_a + t * h.
struct SignLines {
  std::vector<Ray> rays;
  std::array<std::size_t, 3> first;  // index of the first line of each axis
};

SignLines make_sign_lines(const Grid& grid, const Vector3f& jitter, float reach) {
  SignLines lines;
  for (int a = 0; a < 3; ++a) {
    lines.first[a] = lines.rays.size();
    const int b = a == 0 ? 1 : 0;
    const int c = a == 2 ? 1 : 2;
    const Vector3f axis = Vector3f::Unit(a);
    const float length = grid.coordinate[a].back() - grid.coordinate[a].front() + 2 * reach;
    for (int ib = 0; ib < grid.n[b]; ++ib) {
      for (int ic = 0; ic < grid.n[c]; ++ic) {
        Vector3f origin;
        origin[a] = grid.coordinate[a].front() - reach;
        origin[b] = grid.coordinate[b][ib] + jitter[b];
        origin[c] = grid.coordinate[c][ic] + jitter[c];
        lines.rays.push_back(Ray{.origin = origin, .direction = axis, .tnear = 0.f, .tfar = length});
      }
    }
  }
  return lines;
}

// Per node, two bits per axis: bit 2a "crossings within reach on both sides along a", bit 2a+1 "on at least
// one side"; nodes whose flags rule out any vote skip it.
std::vector<std::uint8_t> window_flags(const Grid& grid, const SignLines& lines, const detail::LineCrossings& crossings,
                                       const Vector3f& jitter, float reach) {
  std::vector<std::uint8_t> flags(grid.size(), 0);
  for (int a = 0; a < 3; ++a) {
    const int b = a == 0 ? 1 : 0;
    const int c = a == 2 ? 1 : 2;
    const float origin = grid.coordinate[a].front() - reach;
    tbb::parallel_for(tbb::blocked_range<int>(0, grid.n[b]), [&](const tbb::blocked_range<int>& r) {
      for (int ib = r.begin(); ib != r.end(); ++ib) {
        for (int ic = 0; ic < grid.n[c]; ++ic) {
          const auto line = crossings.line(lines.first[a] + static_cast<std::size_t>(ib) * grid.n[c] + ic);
          if (line.empty()) continue;
          std::size_t below_begin = 0, split = 0, above_end = 0;  // (s - reach, s) = [below_begin, split)
          for (int t = 0; t < grid.n[a]; ++t) {
            const float s = grid.coordinate[a][t] + jitter[a] - origin;
            while (below_begin < line.size() && line[below_begin].t <= s - reach) ++below_begin;
            while (split < line.size() && line[split].t < s) ++split;
            while (above_end < line.size() && line[above_end].t < s + reach) ++above_end;
            const bool below = split > below_begin, above = above_end > split;
            if (!below && !above) continue;
            std::array<int, 3> ijk;
            ijk[a] = t;
            ijk[b] = ib;
            ijk[c] = ic;
            const std::size_t v = ijk[0] * grid.stride[0] + ijk[1] * grid.stride[1] + ijk[2];
            flags[v] |= static_cast<std::uint8_t>((below && above ? 1u << (2 * a) : 0u) | (1u << (2 * a + 1)));
          }
        }
      }
    });
  }
  return flags;
}

// The vote needs crossings on at least two of the six half-lines (an axis with both, or two axes with one).
bool vote_possible(std::uint8_t flags) {
  int half_lines = 0;
  for (int a = 0; a < 3; ++a) {
    if (flags & (1u << (2 * a))) half_lines += 2;
    else if (flags & (1u << (2 * a + 1))) half_lines += 1;
  }
  return half_lines >= 2;
}

void apply_sign(const RayIndex& index, const Grid& grid, float voxel, float reach, bool winding,
                std::vector<float>& values) {
  const Vector3f jitter = (sign_jitter_fraction * voxel).cast<float>();
  const SignLines lines = make_sign_lines(grid, jitter, reach);
  detail::ComponentMap components(index);
  Progress progress("sdf: sign rays", static_cast<std::int64_t>(lines.rays.size()));
  const detail::LineCrossings crossings = detail::trace_lines(
      index, components, lines.rays,
      [](void* user, std::size_t traced) { static_cast<Progress*>(user)->set(static_cast<std::int64_t>(traced)); },
      &progress);
  progress.finish();

  const std::vector<std::uint8_t> flags = window_flags(grid, lines, crossings, jitter, reach);
  std::array<float, 3> origin;
  for (int a = 0; a < 3; ++a) origin[a] = grid.coordinate[a].front() - reach;
  const int nx = grid.n[0], ny = grid.n[1], nz = grid.n[2];
  tbb::parallel_for(tbb::blocked_range2d<int>(0, nx, 0, ny), [&](const tbb::blocked_range2d<int>& r) {
    for (int i = r.rows().begin(); i != r.rows().end(); ++i) {
      for (int j = r.cols().begin(); j != r.cols().end(); ++j) {
        for (int k = 0; k < nz; ++k) {
          const std::size_t v = i * grid.stride[0] + j * grid.stride[1] + k;
          if (!vote_possible(flags[v])) continue;
          const std::array<std::span<const detail::Crossing>, 3> through = {
              crossings.line(lines.first[0] + static_cast<std::size_t>(j) * nz + k),
              crossings.line(lines.first[1] + static_cast<std::size_t>(i) * nz + k),
              crossings.line(lines.first[2] + static_cast<std::size_t>(i) * ny + j)};
          const std::array<float, 3> s = {grid.coordinate[0][i] + jitter[0] - origin[0],
                                          grid.coordinate[1][j] + jitter[1] - origin[1],
                                          grid.coordinate[2][k] + jitter[2] - origin[2]};
          if (detail::inside_vote(through, s, reach, winding)) values[v] = -values[v];
        }
      }
    }
  });
}

}  // namespace

SignMethod parse_sign_method(std::string_view text) {
  if (text == "rays") return SignMethod::rays;
  if (text == "parity") return SignMethod::parity;
  if (text == "none") return SignMethod::none;
  throw Error("unknown SDF sign method", {.field = "sdf.sign", .value = std::string(text), .expected = "rays | parity | none"});
}

SdfGrid build_sdf(const RayIndex& index, const Eigen::Vector3d& center, const Eigen::Vector3d& box_size,
                  double voxel_size, SignMethod sign, float sign_reach) {
  require(std::isfinite(voxel_size) && voxel_size > 0, "the voxel size must be a positive length",
          {.field = "sdf.voxel_size", .value = std::to_string(voxel_size), .expected = "> 0 (metres)"});
  require(center.allFinite(), "the SDF centre must be finite", {.field = "center"});
  require(std::isfinite(sign_reach) && sign_reach > 0.f, "the sign reach must be a positive length",
          {.field = "sdf.sign_reach", .value = std::to_string(sign_reach), .expected = "> 0 (metres)"});
  Grid grid;
  SdfGrid out;
  for (int a = 0; a < 3; ++a) {
    require(std::isfinite(box_size[a]) && box_size[a] > 0, "the SDF box must have a positive size on every axis",
            {.field = "sdf.box_size", .value = std::to_string(box_size[a]), .expected = "> 0 (metres)"});
    const double nodes = std::round(box_size[a] / voxel_size) + 1;
    require(nodes <= 1 << 20, "the SDF box is too many voxels across",
            {.field = "sdf.box_size", .value = std::to_string(nodes) + " nodes", .expected = "<= 1048576"});
    grid.n[a] = std::max(2, static_cast<int>(nodes));
    out.min[a] = center[a] - 0.5 * (grid.n[a] - 1) * voxel_size;
    out.max[a] = center[a] + 0.5 * (grid.n[a] - 1) * voxel_size;
    grid.coordinate[a].resize(grid.n[a]);
    for (int i = 0; i < grid.n[a]; ++i) grid.coordinate[a][i] = static_cast<float>(out.min[a] + i * voxel_size);
  }
  require(grid.size() <= max_nodes, "the SDF grid would be too large",
          {.field = "sdf.box_size / sdf.voxel_size", .value = std::to_string(grid.size()) + " nodes",
           .expected = "<= " + std::to_string(max_nodes)});
  grid.stride = {static_cast<std::size_t>(grid.n[1]) * grid.n[2], static_cast<std::size_t>(grid.n[2]), 1};
  out.dim_x = grid.n[0];
  out.dim_y = grid.n[1];
  out.dim_z = grid.n[2];

  const float voxel = static_cast<float>(voxel_size);
  const float band = band_voxels * voxel;
  Field field{std::vector<float>(grid.size(), infinity), std::vector<std::uint64_t>(grid.size(), no_triangle), {}};
  Stopwatch watch;
  exact_band(index, grid, band, field);
  watch.lap("band");
  // Far field, coarse to fine: unbounded queries on every 16th node, propagation over every 4th node to bound
  // the queries there, then propagation over all nodes.
  const Picks coarse = every(grid, 16), medium = every(grid, 4), all = every(grid, 1);
  exact_seeds(index, grid, coarse, band, field);
  field.gather_triangles(index);
  propagate(grid, field, medium, band);
  exact_seeds(index, grid, medium, band, field);
  field.gather_triangles(index);
  watch.lap("seeds");
  for (int round = 0; round < full_rounds; ++round) propagate(grid, field, all, band);
  watch.lap("propagate");
  require(field.distance[0] < infinity, "the scene has no triangles to measure distances to",
          {.field = "scene"});
  std::vector<std::uint64_t>().swap(field.triangle);
  out.values = std::move(field.distance);

  if (sign != SignMethod::none) apply_sign(index, grid, voxel, sign_reach, sign == SignMethod::rays, out.values);
  watch.lap("sign");
  return out;
}

}  // namespace genzi::scene
