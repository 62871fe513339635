#pragma once
// The broad phase of body self-collision: every pair of overlapping axis-aligned boxes among one set, found
// through a uniform grid. Embree's rtcCollide did this before; on the full-size body (20,908 triangle boxes) it
// handed its callback about 620,000 leaf pairs to sort out the 20,000 that overlap, and with its per-call build
// cost 20 ms a search, most of a fit's self-penetration time. The grid visits only boxes that share a cell.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

namespace genzi::lift {

// Closed boxes in float: callers round outwards so that every true overlap survives the conversion. A box with a
// non-finite coordinate, or lower > upper on an axis, is empty.
struct Box {
  float lower[3], upper[3];
};

// For boxes that are not empty (the pair search drops empty ones before it calls this).
bool overlap(const Box& a, const Box& b);

// Decides a candidate pair (a < b); called concurrently from TBB's threads, so it must only read shared state.
using BoxPairTest = std::function<bool(int64_t a, int64_t b)>;

// Three ids per box, a triangle's vertex indices: see overlapping_box_pairs.
using BoxIds = std::array<int32_t, 3>;

struct BoxPairs {
  std::vector<std::pair<int64_t, int64_t>> pairs;  // (a, b) with a < b, sorted
  int64_t overlapping = 0;                         // overlapping pairs, before `keep`
  int64_t sharing_ids = 0;                         // of those, pairs with an id in common
};

// Every pair a < b of overlapping boxes that `keep` accepts (all of them when `keep` is empty), each once; `keep`
// sees each overlapping pair once. With `ids` (one triple per box), overlapping pairs whose triples have a value
// in common are counted and go no further: a mesh's triangles that share a vertex, nearly all of a body's
// overlapping triangle pairs, are settled inside the pair loop instead of by a call to `keep`. Empty boxes overlap nothing. The result does not depend on the thread
// schedule; an exception from `keep` propagates. Memory is linear in the number of boxes whatever their sizes
// and places; time is about linear for boxes of similar size (a mesh's triangles), and a few boxes much larger
// or farther than the rest are each tested against all.
BoxPairs overlapping_box_pairs(std::span<const Box> boxes, const BoxPairTest& keep = {},
                               std::span<const BoxIds> ids = {});

}  // namespace genzi::lift
