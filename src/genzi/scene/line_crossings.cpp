#include "genzi/scene/line_crossings.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>

namespace genzi::scene::detail {
namespace {

constexpr double weld_quantum = 1e-5;  // metres

struct WeldKey {
  std::int64_t x, y, z;
  bool operator==(const WeldKey&) const = default;
};
struct WeldKeyHash {
  std::size_t operator()(const WeldKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(k.y) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

std::uint32_t ComponentMap::component(std::uint32_t geometry, std::uint32_t face) {
  auto found = face_component_.find(geometry);
  if (found == face_component_.end()) {
    const TriangleMesh& mesh = index_->mesh(geometry);
    // Weld: every vertex maps to the first vertex at its quantised position.
    std::unordered_map<WeldKey, std::uint32_t, WeldKeyHash> first_at;
    first_at.reserve(mesh.positions.size());
    std::vector<std::uint32_t> welded(mesh.positions.size());
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      const Eigen::Vector3f& p = mesh.positions[v];
      const WeldKey key{std::llround(p.x() / weld_quantum), std::llround(p.y() / weld_quantum),
                        std::llround(p.z() / weld_quantum)};
      welded[v] = first_at.try_emplace(key, static_cast<std::uint32_t>(v)).first->second;
    }
    UnionFind sets(mesh.positions.size());
    for (const auto& f : mesh.faces) {
      sets.unite(welded[f[0]], welded[f[1]]);
      sets.unite(welded[f[0]], welded[f[2]]);
    }
    std::unordered_map<std::uint32_t, std::uint32_t> compact;
    std::vector<std::uint32_t> labels(mesh.faces.size());
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const std::uint32_t root = sets.find(welded[mesh.faces[f][0]]);
      auto [it, inserted] = compact.try_emplace(root, next_component_);
      if (inserted) ++next_component_;
      labels[f] = it->second;
    }
    found = face_component_.emplace(geometry, std::move(labels)).first;
  }
  return found->second[face];
}

LineCrossings trace_lines(const RayIndex& index, ComponentMap& components, std::span<const Ray> lines,
                          void (*on_progress)(void* user, std::size_t traced), void* user) {
  const std::size_t n = lines.size();
  LineCrossings out;
  out.offsets.assign(n + 1, 0);
  // Chunks bound the memory of the raw hits and give the progress callback something to report.
  constexpr std::size_t chunk = 1u << 14;
  for (std::size_t begin = 0; begin < n; begin += chunk) {
    const std::size_t end = std::min(n, begin + chunk);
    const std::vector<std::vector<Hit>> hits = index.all_hits(lines.subspan(begin, end - begin));
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t first = out.crossings.size();
      for (const Hit& hit : hits[i - begin]) {
        const std::uint32_t component = components.component(hit.geometry, hit.face);
        const float along = hit.normal.dot(lines[i].direction);
        const std::int8_t facing = along > 0.f ? 1 : (along < 0.f ? -1 : 0);
        bool duplicate = false;
        for (std::size_t k = out.crossings.size(); k > first && out.crossings[k - 1].t >= hit.t - crossing_merge_distance; --k) {
          Crossing& earlier = out.crossings[k - 1];
          if (earlier.component == component) {
            if (earlier.facing != facing) earlier.facing = 0;
            duplicate = true;
            break;
          }
        }
        if (!duplicate) out.crossings.push_back({hit.t, component, facing});
      }
      out.offsets[i + 1] = out.crossings.size();
    }
    if (on_progress) on_progress(user, end);
  }
  return out;
}

bool inside_vote(const std::array<std::span<const Crossing>, 3>& lines, const std::array<float, 3>& s, float reach,
                 bool winding) {
  // Per surface piece, six parity bits (bit 2a: the half-line below s on axis a, bit 2a+1: the one above) and
  // the facing of the piece's crossing nearest to s on each half-line, seen walking away from s.
  struct Votes {
    std::uint32_t component;
    std::uint32_t bits;
    std::array<std::int8_t, 6> nearest_facing;
  };
  constexpr std::size_t inline_capacity = 32;
  Votes inline_votes[inline_capacity];
  std::vector<Votes> overflow;
  std::size_t count = 0;
  auto votes_of = [&](std::uint32_t component) -> Votes& {
    Votes* begin = overflow.empty() ? inline_votes : overflow.data();
    for (std::size_t i = 0; i < count; ++i) {
      if (begin[i].component == component) return begin[i];
    }
    const Votes fresh{component, 0u, {2, 2, 2, 2, 2, 2}};  // 2: no crossing seen yet
    if (count == inline_capacity && overflow.empty()) overflow.assign(inline_votes, inline_votes + count);
    ++count;
    if (!overflow.empty()) {
      overflow.push_back(fresh);
      return overflow.back();
    }
    inline_votes[count - 1] = fresh;
    return inline_votes[count - 1];
  };
  for (int a = 0; a < 3; ++a) {
    const auto& line = lines[a];
    auto it = std::lower_bound(line.begin(), line.end(), s[a] - reach,
                               [](const Crossing& c, float t) { return c.t <= t; });
    for (; it != line.end() && it->t < s[a] + reach; ++it) {
      const bool above = it->t >= s[a];
      const int half = 2 * a + (above ? 1 : 0);
      Votes& votes = votes_of(it->component);
      votes.bits ^= 1u << half;
      // Crossings come in increasing t: below s the last one is the nearest, above s the first one.
      if (!above) {
        votes.nearest_facing[half] = static_cast<std::int8_t>(-it->facing);
      } else if (votes.nearest_facing[half] == 2) {
        votes.nearest_facing[half] = it->facing;
      }
    }
  }
  const Votes* begin = overflow.empty() ? inline_votes : overflow.data();
  for (std::size_t i = 0; i < count; ++i) {
    if (std::popcount(begin[i].bits) >= 4) return true;
    if (!winding) continue;
    int leaving = 0, entering = 0;
    for (int half = 0; half < 6; ++half) {
      if (!(begin[i].bits & (1u << half))) continue;
      if (begin[i].nearest_facing[half] == 1) ++leaving;
      if (begin[i].nearest_facing[half] == -1) ++entering;
    }
    if (leaving >= 2 && leaving > entering) return true;
  }
  return false;
}

}  // namespace genzi::scene::detail
