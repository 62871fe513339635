// A uniform grid hashed into buckets by a counting sort. Each box is entered in every cell it touches; a pair is
// reported only from the cell holding the lower corner of the two boxes' intersection, so once, whatever the
// number of cells the two share. The cell edge and the grid's origin come from medians, so a few huge or far
// boxes change neither; boxes that would touch more than a few cells are kept out of the grid and tested against
// every box instead. The edge grows only while such boxes are more than a small share.
#include "genzi/lift/box_pairs.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <tuple>

#include "genzi/core/error.h"

namespace genzi::lift {
namespace {

constexpr double kCellsPerMedianBox = 2.0;  // cell edge / median largest box extent
constexpr double kMaxCellsPerBox = 27;      // beyond this a box is tested against all boxes instead
constexpr double kCellLimit = 1 << 30;      // cell coordinates are clamped to +-this (int32)
constexpr std::size_t kLayoutSample = 4096;  // about this many boxes place the grid

// Empty: a non-finite coordinate, or lower > upper on an axis.
bool valid(const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(b.lower[k]) || !std::isfinite(b.upper[k]) || b.lower[k] > b.upper[k]) return false;
  return true;
}

using Cell = std::array<int32_t, 3>;

struct Grid {
  std::array<double, 3> origin{};
  double inverse_edge = 1;

  // Monotone in each coordinate, clamped: a point inside two boxes lies in a cell both boxes touch. Entries and
  // the deduplicating corner test must use this one function.
  Cell cell(const float* point) const {
    Cell c;
    for (std::size_t k = 0; k < 3; ++k) {
      const double i = std::floor((double(point[k]) - origin[k]) * inverse_edge);
      c[k] = static_cast<int32_t>(std::clamp(i, -kCellLimit, kCellLimit));
    }
    return c;
  }

  double cells_touched(const Box& b) const {
    const Cell lo = cell(b.lower), hi = cell(b.upper);
    double count = 1;
    for (std::size_t k = 0; k < 3; ++k) count *= double(hi[k]) - double(lo[k]) + 1;
    return count;
  }
};

// std::array's == goes through memcmp, a library call: this runs for every pair of entries in a bucket.
bool same_cell(const Cell& a, const Cell& b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

std::size_t cell_hash(const Cell& c) {
  uint64_t h = uint64_t(uint32_t(c[0]));
  h = h * 0x9E3779B97F4A7C15ull ^ uint64_t(uint32_t(c[1]));
  h = h * 0x9E3779B97F4A7C15ull ^ uint64_t(uint32_t(c[2]));
  return std::size_t(h * 0x9E3779B97F4A7C15ull);
}

bool share_id(const BoxIds& a, const BoxIds& b) {
  for (int32_t i : a)
    for (int32_t j : b)
      if (i == j) return true;
  return false;
}

// The box and its ids are copied in: a cell's entries are then one contiguous run for the pair loop.
struct Entry {
  Cell cell;
  Cell lower_cell;  // the cell of the box's lower corner
  int32_t index;
  Box box;
  BoxIds ids;
};

double median(std::vector<double>& values) {
  const auto middle = values.begin() + std::ptrdiff_t(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

struct Layout {
  Grid grid;
  std::vector<int32_t> gridded, large;  // boxes entered in the grid, boxes tested against all
  std::vector<int32_t> cells;           // the cells each gridded box touches
  std::vector<char> is_large;           // per box index
};

Layout lay_out(std::span<const Box> boxes, const std::vector<int32_t>& live) {
  Layout layout;
  // The medians only place the grid (every origin and edge give the same pairs), so a regular sample does.
  const std::size_t step = std::max<std::size_t>(1, live.size() / kLayoutSample);
  std::vector<double> extents, centre[3];
  for (std::size_t s = 0; s < live.size(); s += step) {
    const Box& b = boxes[std::size_t(live[s])];
    double largest = 0;
    for (int k = 0; k < 3; ++k) {
      largest = std::max(largest, double(b.upper[k]) - double(b.lower[k]));
      centre[k].push_back(0.5 * (double(b.lower[k]) + double(b.upper[k])));
    }
    extents.push_back(largest);
  }
  for (std::size_t k = 0; k < 3; ++k) layout.grid.origin[k] = median(centre[k]);
  double edge = kCellsPerMedianBox * median(extents);
  if (!(edge > 0)) edge = 1;  // most boxes are points: any edge does
  // Few large boxes: their all-pairs tests cost at most about live^2 / 64.
  const std::size_t large_allowed = std::max<std::size_t>(16, live.size() / 64);
  for (;;) {
    layout.grid.inverse_edge = 1 / edge;
    layout.gridded.clear();
    layout.cells.clear();
    layout.large.clear();
    for (int32_t i : live) {
      const double cells = layout.grid.cells_touched(boxes[std::size_t(i)]);
      if (cells <= kMaxCellsPerBox) {
        layout.gridded.push_back(i);
        layout.cells.push_back(static_cast<int32_t>(cells));
      } else {
        layout.large.push_back(i);
      }
    }
    if (layout.large.size() <= large_allowed || !std::isfinite(2 * edge)) break;
    edge *= 2;
  }
  layout.is_large.assign(boxes.size(), 0);
  for (int32_t i : layout.large) layout.is_large[std::size_t(i)] = 1;
  return layout;
}

struct Found {
  std::vector<std::pair<int64_t, int64_t>> pairs;
  int64_t overlapping = 0;
  int64_t sharing_ids = 0;

  void consider(int64_t a, int64_t b, bool shared, const BoxPairTest& keep) {
    ++overlapping;
    if (shared) {
      ++sharing_ids;
      return;
    }
    if (a > b) std::swap(a, b);
    if (!keep || keep(a, b)) pairs.emplace_back(a, b);
  }
};

}  // namespace

bool overlap(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k) {
    if (a.upper[k] < b.lower[k] || b.upper[k] < a.lower[k]) return false;
  }
  return true;
}

BoxPairs overlapping_box_pairs(std::span<const Box> boxes, const BoxPairTest& keep, std::span<const BoxIds> ids) {
  require(boxes.size() < std::size_t(std::numeric_limits<int32_t>::max()), "too many boxes for the collision grid",
          {.field = "boxes", .value = std::to_string(boxes.size()), .expected = "< 2^31"});
  require(ids.empty() || ids.size() == boxes.size(), "the box ids do not match the boxes",
          {.field = "ids", .value = std::to_string(ids.size()), .expected = std::to_string(boxes.size()) + " or none"});
  // Without ids every box gets its own, so no pair shares any.
  const auto ids_of = [&](int32_t i) { return ids.empty() ? BoxIds{-1 - i, -1 - i, -1 - i} : ids[std::size_t(i)]; };
  BoxPairs result;
  std::vector<int32_t> live;
  live.reserve(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    if (valid(boxes[i])) live.push_back(static_cast<int32_t>(i));
  if (live.size() < 2) return result;
  const Layout layout = lay_out(boxes, live);
  const Grid& grid = layout.grid;

  // The entries in parallel, each box's at its offset, each with its hash bucket.
  std::vector<std::size_t> offsets(layout.gridded.size() + 1, 0);
  for (std::size_t g = 0; g < layout.gridded.size(); ++g) offsets[g + 1] = offsets[g] + std::size_t(layout.cells[g]);
  const std::size_t num_entries = offsets.back();
  const std::size_t num_buckets = std::bit_ceil(std::max<std::size_t>(num_entries, 1));
  const int shift = 64 - std::countr_zero(num_buckets);
  auto bucket = [&](const Cell& c) { return shift >= 64 ? std::size_t(0) : cell_hash(c) >> shift; };
  std::vector<Entry> entries(num_entries);
  std::vector<std::size_t> entry_buckets(num_entries);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, layout.gridded.size(), 1024), [&](const auto& range) {
    for (std::size_t g = range.begin(); g != range.end(); ++g) {
      const int32_t i = layout.gridded[g];
      const Box& b = boxes[std::size_t(i)];
      const Cell lo = grid.cell(b.lower), hi = grid.cell(b.upper);
      std::size_t e = offsets[g];
      for (int32_t x = lo[0]; x <= hi[0]; ++x)
        for (int32_t y = lo[1]; y <= hi[1]; ++y)
          for (int32_t z = lo[2]; z <= hi[2]; ++z, ++e) {
            entries[e] = {{x, y, z}, lo, i, b, ids_of(i)};
            entry_buckets[e] = bucket(entries[e].cell);
          }
    }
  });

  // Counting sort of the entries into hash buckets; a bucket may mix cells, so pairs compare cells too.
  std::vector<std::size_t> starts(num_buckets + 1, 0);
  for (std::size_t b : entry_buckets) ++starts[b + 1];
  for (std::size_t k = 0; k < num_buckets; ++k) starts[k + 1] += starts[k];
  std::vector<Entry> sorted(num_entries);
  {
    std::vector<std::size_t> next(starts.begin(), starts.end() - 1);
    for (std::size_t e = 0; e < num_entries; ++e) sorted[next[entry_buckets[e]]++] = entries[e];
  }
  entries = {};

  tbb::enumerable_thread_specific<Found> found;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_buckets, 1024), [&](const auto& range) {
    Found& local = found.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      // A sweep along x in each cell: the bucket's entries by cell, then by lower x, so the partners of an entry
      // are the run after it up to the first that starts past its upper x.
      const auto first = sorted.begin() + std::ptrdiff_t(starts[k]), last = sorted.begin() + std::ptrdiff_t(starts[k + 1]);
      std::sort(first, last, [](const Entry& a, const Entry& b) {
        return std::tie(a.cell[0], a.cell[1], a.cell[2], a.box.lower[0]) <
               std::tie(b.cell[0], b.cell[1], b.cell[2], b.box.lower[0]);
      });
      for (std::size_t i = starts[k]; i < starts[k + 1]; ++i) {
        const Entry& p = sorted[i];
        for (std::size_t j = i + 1; j < starts[k + 1]; ++j) {
          const Entry& q = sorted[j];
          if (!same_cell(p.cell, q.cell) || q.box.lower[0] > p.box.upper[0]) break;
          if (!overlap(p.box, q.box)) continue;
          // The cell of the intersection's lower corner: Grid::cell is monotone on each axis, so it is the larger
          // of the two boxes' lower-corner cells, with no floating point here.
          const Cell corner = {std::max(p.lower_cell[0], q.lower_cell[0]), std::max(p.lower_cell[1], q.lower_cell[1]),
                               std::max(p.lower_cell[2], q.lower_cell[2])};
          if (!same_cell(corner, p.cell)) continue;
          local.consider(p.index, q.index, share_id(p.ids, q.ids), keep);
        }
      }
    }
  });
  // Each large box against every box; two large boxes meet once, from the smaller index.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, layout.large.size()), [&](const auto& range) {
    Found& local = found.local();
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const int32_t a = layout.large[k];
      const Box& box_a = boxes[std::size_t(a)];
      for (int32_t b : live) {
        if (b == a || (b < a && layout.is_large[std::size_t(b)])) continue;
        if (overlap(box_a, boxes[std::size_t(b)])) local.consider(a, b, share_id(ids_of(a), ids_of(b)), keep);
      }
    }
  });
  for (Found& f : found) {
    result.pairs.insert(result.pairs.end(), f.pairs.begin(), f.pairs.end());
    result.overlapping += f.overlapping;
    result.sharing_ids += f.sharing_ids;
  }
  std::sort(result.pairs.begin(), result.pairs.end());
  return result;
}

}  // namespace genzi::lift
