// A uniform grid hashed into buckets by a counting sort. Each box is entered in every cell it touches; a pair is
// reported only from the cell holding the lower corner of the two boxes' intersection, so once, whatever the
// number of cells the two share. The cell edge follows the boxes' size, and grows while the boxes would make
// too many entries (one huge box among small ones), so memory stays linear in the number of boxes.
#include "genzi/lift/box_pairs.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace genzi::lift {
namespace {

constexpr int kCellBits = 21;  // three axes in one 64-bit key
constexpr int64_t kMaxCell = (int64_t(1) << kCellBits) - 1;
constexpr double kCellsPerMeanBox = 2.0;  // cell edge / mean largest box extent (measured on the full-size body)

bool finite(const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(b.lower[k]) || !std::isfinite(b.upper[k])) return false;
  return true;
}

using Cell = std::array<int64_t, 3>;

struct Grid {
  std::array<double, 3> origin{};
  double edge = 1;
  double inverse_edge = 1;

  void set_edge(double e) {
    edge = e;
    inverse_edge = 1 / e;
  }

  // Monotone in each coordinate, clamped at the grid's ends: a point inside two boxes lies in a cell both touch.
  // Entries and the deduplicating corner test must use this one function.
  Cell cell(const float* point) const {
    Cell c;
    for (int k = 0; k < 3; ++k) {
      const double i = std::floor((double(point[k]) - origin[static_cast<std::size_t>(k)]) * inverse_edge);
      c[static_cast<std::size_t>(k)] = static_cast<int64_t>(std::clamp(i, 0.0, double(kMaxCell)));
    }
    return c;
  }

  double cells_touched(const Box& b) const {
    const Cell lo = cell(b.lower), hi = cell(b.upper);
    double count = 1;
    for (std::size_t k = 0; k < 3; ++k) count *= double(hi[k] - lo[k] + 1);
    return count;
  }
};

uint64_t cell_key(const Cell& c) {
  return uint64_t(c[0]) << (2 * kCellBits) | uint64_t(c[1]) << kCellBits | uint64_t(c[2]);
}

// The box is copied in: a cell's entries are then one contiguous run for the pair loop.
struct Entry {
  uint64_t key;
  int64_t index;
  Box box;
};

Grid make_grid(std::span<const Box> boxes, const std::vector<int64_t>& live) {
  Grid grid;
  std::array<double, 3> lower, upper;
  lower.fill(std::numeric_limits<double>::infinity());
  upper.fill(-std::numeric_limits<double>::infinity());
  double extent_sum = 0;
  for (int64_t i : live) {
    const Box& b = boxes[static_cast<std::size_t>(i)];
    double largest = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      lower[k] = std::min(lower[k], double(b.lower[k]));
      upper[k] = std::max(upper[k], double(b.upper[k]));
      largest = std::max(largest, double(b.upper[k]) - double(b.lower[k]));
    }
    extent_sum += largest;
  }
  grid.origin = lower;
  double span = 0;
  for (std::size_t k = 0; k < 3; ++k) span = std::max(span, upper[k] - lower[k]);
  const double edge = std::max(kCellsPerMeanBox * extent_sum / double(live.size()), span / double(kMaxCell));
  grid.set_edge(edge > 0 ? edge : 1);  // 0: every box is the same point

  const double budget = 16.0 * double(live.size()) + 4096.0;
  for (;;) {
    double entries = 0;
    for (int64_t i : live) entries += grid.cells_touched(boxes[static_cast<std::size_t>(i)]);
    if (entries <= budget) break;
    grid.set_edge(2 * grid.edge);
  }
  return grid;
}

struct Found {
  std::vector<std::pair<int64_t, int64_t>> pairs;
  int64_t overlapping = 0;
};

}  // namespace

bool overlap(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k) {
    if (a.upper[k] < b.lower[k] || b.upper[k] < a.lower[k]) return false;
  }
  return true;
}

BoxPairs overlapping_box_pairs(std::span<const Box> boxes, const BoxPairTest& keep) {
  BoxPairs result;
  std::vector<int64_t> live;
  live.reserve(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    if (finite(boxes[i])) live.push_back(static_cast<int64_t>(i));
  if (live.size() < 2) return result;
  const Grid grid = make_grid(boxes, live);

  std::vector<Entry> entries;
  for (int64_t i : live) {
    const Box& b = boxes[static_cast<std::size_t>(i)];
    const Cell lo = grid.cell(b.lower), hi = grid.cell(b.upper);
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) entries.push_back({cell_key({x, y, z}), i, b});
  }

  // Counting sort of the entries into hash buckets; a bucket may mix cells, so pairs compare keys too.
  const std::size_t num_buckets = std::bit_ceil(entries.size());
  const int shift = 64 - std::countr_zero(num_buckets);
  auto bucket = [&](uint64_t key) {
    return shift >= 64 ? std::size_t(0) : std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift);
  };
  std::vector<std::size_t> starts(num_buckets + 1, 0);
  for (const Entry& e : entries) ++starts[bucket(e.key) + 1];
  for (std::size_t k = 0; k < num_buckets; ++k) starts[k + 1] += starts[k];
  std::vector<Entry> sorted(entries.size());
  {
    std::vector<std::size_t> next(starts.begin(), starts.end() - 1);
    for (const Entry& e : entries) sorted[next[bucket(e.key)]++] = e;
  }

  tbb::enumerable_thread_specific<Found> found;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_buckets, 1024), [&](const auto& range) {
    Found& local = found.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      for (std::size_t i = starts[k]; i < starts[k + 1]; ++i) {
        for (std::size_t j = i + 1; j < starts[k + 1]; ++j) {
          const Entry& p = sorted[i];
          const Entry& q = sorted[j];
          if (p.key != q.key || !overlap(p.box, q.box)) continue;
          float corner[3];
          for (int d = 0; d < 3; ++d) corner[d] = std::max(p.box.lower[d], q.box.lower[d]);
          if (cell_key(grid.cell(corner)) != p.key) continue;
          ++local.overlapping;
          const int64_t a = std::min(p.index, q.index), b = std::max(p.index, q.index);
          if (!keep || keep(a, b)) local.pairs.emplace_back(a, b);
        }
      }
    }
  });
  for (Found& f : found) {
    result.pairs.insert(result.pairs.end(), f.pairs.begin(), f.pairs.end());
    result.overlapping += f.overlapping;
  }
  std::sort(result.pairs.begin(), result.pairs.end());
  return result;
}

}  // namespace genzi::lift
