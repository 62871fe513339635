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
                          void (*on_wave)(void* user, std::size_t running), void* user) {
  const std::size_t n = lines.size();
  std::vector<std::vector<Crossing>> per_line(n);
  struct LastHit {
    std::uint32_t geometry = Hit::none, face = Hit::none;
  };
  std::vector<LastHit> last(n);
  std::vector<float> tnear(n);
  std::vector<std::uint32_t> running(n);
  for (std::size_t i = 0; i < n; ++i) {
    tnear[i] = lines[i].tnear;
    running[i] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::uint32_t> still_running;
  std::vector<Ray> batch;
  std::vector<Hit> hits;
  while (!running.empty()) {
    batch.resize(running.size());
    hits.resize(running.size());
    for (std::size_t k = 0; k < running.size(); ++k) {
      batch[k] = lines[running[k]];
      batch[k].tnear = tnear[running[k]];
    }
    index.intersect(batch, hits);
    still_running.clear();
    for (std::size_t k = 0; k < running.size(); ++k) {
      const Hit& hit = hits[k];
      if (!hit.hit()) continue;
      const std::uint32_t line = running[k];
      LastHit& previous = last[line];
      // Restarting just past t skips the triangle that was hit (the same ray gives it the same t); should
      // rounding ever return it again, step past it by the merge distance instead.
      const bool repeat = previous.geometry == hit.geometry && previous.face == hit.face;
      tnear[line] = repeat ? hit.t + crossing_merge_distance : std::nextafter(hit.t, INFINITY);
      previous = {hit.geometry, hit.face};
      still_running.push_back(line);
      if (repeat) continue;
      const std::uint32_t component = components.component(hit.geometry, hit.face);
      auto& crossings = per_line[line];
      bool duplicate = false;
      for (auto it = crossings.rbegin(); it != crossings.rend() && it->t >= hit.t - crossing_merge_distance; ++it) {
        if (it->component == component) {
          duplicate = true;
          break;
        }
      }
      if (!duplicate) crossings.push_back({hit.t, component});
    }
    running.swap(still_running);
    if (on_wave) on_wave(user, running.size());
  }

  LineCrossings out;
  out.offsets.resize(n + 1);
  out.offsets[0] = 0;
  for (std::size_t i = 0; i < n; ++i) out.offsets[i + 1] = out.offsets[i] + per_line[i].size();
  out.crossings.reserve(out.offsets[n]);
  for (auto& crossings : per_line) {
    out.crossings.insert(out.crossings.end(), crossings.begin(), crossings.end());
    std::vector<Crossing>().swap(crossings);
  }
  return out;
}

bool inside_vote(const std::array<std::span<const Crossing>, 3>& lines, const std::array<float, 3>& s, float reach) {
  // Per surface piece, six parity bits: bit 2a is the half-line below s on axis a, bit 2a+1 the one above.
  struct Votes {
    std::uint32_t component;
    std::uint32_t bits;
  };
  constexpr std::size_t inline_capacity = 32;
  Votes inline_votes[inline_capacity];
  std::vector<Votes> overflow;
  std::size_t count = 0;
  auto toggle = [&](std::uint32_t component, std::uint32_t bit) {
    Votes* begin = overflow.empty() ? inline_votes : overflow.data();
    for (std::size_t i = 0; i < count; ++i) {
      if (begin[i].component == component) {
        begin[i].bits ^= bit;
        return;
      }
    }
    if (count == inline_capacity && overflow.empty()) overflow.assign(inline_votes, inline_votes + count);
    if (!overflow.empty()) {
      overflow.push_back({component, bit});
    } else {
      inline_votes[count] = {component, bit};
    }
    ++count;
  };
  for (int a = 0; a < 3; ++a) {
    const auto& line = lines[a];
    auto it = std::lower_bound(line.begin(), line.end(), s[a] - reach,
                               [](const Crossing& c, float t) { return c.t <= t; });
    for (; it != line.end() && it->t < s[a] + reach; ++it) {
      toggle(it->component, 1u << (2 * a + (it->t < s[a] ? 0 : 1)));
    }
  }
  const Votes* begin = overflow.empty() ? inline_votes : overflow.data();
  for (std::size_t i = 0; i < count; ++i) {
    if (std::popcount(begin[i].bits) >= 4) return true;
  }
  return false;
}

}  // namespace genzi::scene::detail
