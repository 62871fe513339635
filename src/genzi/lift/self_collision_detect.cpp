// rtcCollide over a user geometry whose primitives are the triangles' boxes. Embree calls back from its TBB
// workers with batches of box-overlapping primitive pairs; each worker confirms its pairs exactly and keeps
// them in its own list, so the callback takes no lock.
#include "genzi/lift/self_collision_detect.h"

#include <Eigen/Geometry>
#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include "genzi/core/error.h"
#include "genzi/lift/triangle_intersection.h"
#include "genzi/scene/embree_handles.h"

namespace genzi::lift {
namespace {


using FacePair = std::pair<int64_t, int64_t>;

void check_embree(RTCDevice device, const char* during) {
  const RTCError code = rtcGetDeviceError(device);
  if (code != RTC_ERROR_NONE) {
    throw Error(std::string("Embree failed during ") + during, {.field = "embree", .value = std::to_string(code)});
  }
}

// Float boxes that contain the double triangles: rounding outwards keeps every true overlap a candidate.
struct Box {
  float lower[3], upper[3];
};

bool overlap(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k) {
    if (a.upper[k] < b.lower[k] || b.upper[k] < a.lower[k]) return false;
  }
  return true;
}

Box bounding_box(const Triangle& t, double inflate) {
  Box box;
  for (int k = 0; k < 3; ++k) {
    const double low = std::min({t[0][k], t[1][k], t[2][k]}) - inflate;
    const double high = std::max({t[0][k], t[1][k], t[2][k]}) + inflate;
    box.lower[k] = std::nextafter(static_cast<float>(low), -std::numeric_limits<float>::infinity());
    box.upper[k] = std::nextafter(static_cast<float>(high), std::numeric_limits<float>::infinity());
  }
  return box;
}

using PairTest = std::function<bool(int64_t a, int64_t b)>;

struct CollideState {
  const std::vector<Box>* boxes = nullptr;
  const PairTest* keep = nullptr;
  std::atomic<int64_t> candidates{0};
  tbb::enumerable_thread_specific<std::vector<FacePair>> found;
  std::mutex failure_mutex;
  std::exception_ptr failure;
};

void box_bounds(const RTCBoundsFunctionArguments* args) {
  const auto& box = (*static_cast<const std::vector<Box>*>(args->geometryUserPtr))[args->primID];
  RTCBounds* out = args->bounds_o;
  out->lower_x = box.lower[0];
  out->lower_y = box.lower[1];
  out->lower_z = box.lower[2];
  out->upper_x = box.upper[0];
  out->upper_y = box.upper[1];
  out->upper_z = box.upper[2];
}

// Embree's self-collision (scene0 == scene1) reports every overlapping pair in both orders, and a primitive
// against itself, and with user geometry it pairs whole leaves, not only overlapping boxes: the (smaller, larger)
// report of two overlapping boxes alone is tested.
void confirm_pairs(void* user, RTCCollision* collisions, unsigned num_collisions) {
  auto& state = *static_cast<CollideState*>(user);
  try {
    auto& found = state.found.local();
    int64_t candidates = 0;
    for (unsigned i = 0; i < num_collisions; ++i) {
      const int64_t a = collisions[i].primID0, b = collisions[i].primID1;
      const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
      if (a >= b || !overlap((*state.boxes)[ia], (*state.boxes)[ib])) continue;
      ++candidates;
      if ((*state.keep)(a, b)) found.emplace_back(a, b);
    }
    state.candidates.fetch_add(candidates, std::memory_order_relaxed);
  } catch (...) {
    std::lock_guard lock(state.failure_mutex);
    if (!state.failure) state.failure = std::current_exception();
  }
}

// Every pair a < b of overlapping boxes that `keep` accepts, sorted; `candidates` counts the overlapping pairs.
std::vector<FacePair> collide_boxes(const std::vector<Box>& boxes, const PairTest& keep, int64_t& candidates) {
  std::vector<FacePair> pairs;
  candidates = 0;
  if (boxes.size() < 2) return pairs;
  require(boxes.size() < std::numeric_limits<unsigned>::max(), "too many faces for Embree",
          {.field = "faces", .value = std::to_string(boxes.size())});
  // One device for the process: creating one costs milliseconds (thread pools), and a fit detects 800 times.
  static const scene::EmbreeDevice device(rtcNewDevice(nullptr));
  if (!device) throw Error("cannot create the Embree device", {.field = "embree"});
  scene::EmbreeScene collision_scene(rtcNewScene(device.get()));
  // The scene lives for one query: a quick build beats a tight tree.
  rtcSetSceneBuildQuality(collision_scene.get(), RTC_BUILD_QUALITY_LOW);
  {
    scene::EmbreeGeometry geometry(rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_USER));
    rtcSetGeometryUserPrimitiveCount(geometry.get(), static_cast<unsigned>(boxes.size()));
    rtcSetGeometryUserData(geometry.get(), const_cast<std::vector<Box>*>(&boxes));
    rtcSetGeometryBoundsFunction(geometry.get(), &box_bounds, nullptr);
    rtcCommitGeometry(geometry.get());
    rtcAttachGeometry(collision_scene.get(), geometry.get());
  }
  rtcCommitScene(collision_scene.get());
  check_embree(device.get(), "the collision scene build");

  CollideState state;
  state.boxes = &boxes;
  state.keep = &keep;
  rtcCollide(collision_scene.get(), collision_scene.get(), &confirm_pairs, &state);
  check_embree(device.get(), "rtcCollide");
  if (state.failure) std::rethrow_exception(state.failure);

  for (auto& found : state.found) pairs.insert(pairs.end(), found.begin(), found.end());
  std::sort(pairs.begin(), pairs.end());
  candidates = state.candidates.load();
  return pairs;
}

std::vector<Triangle> gather_triangles(std::span<const Eigen::Vector3d> vertices,
                                       std::span<const std::array<int64_t, 3>> faces) {
  std::vector<Triangle> triangles(faces.size());
  const auto num_vertices = static_cast<int64_t>(vertices.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int64_t v = faces[f][static_cast<std::size_t>(k)];
      // Checked before building the error's strings: this loop runs for every face at every fit step.
      if (v < 0 || v >= num_vertices) {
        throw Error("face refers to a vertex that does not exist",
                    {.field = "faces[" + std::to_string(f) + "]", .value = std::to_string(v),
                     .expected = "0 <= index < " + std::to_string(num_vertices)});
      }
      triangles[f][static_cast<std::size_t>(k)] = vertices[static_cast<std::size_t>(v)];
    }
  }
  return triangles;
}

void keep_capacity(TriangleCollisions& result, int64_t capacity) {
  const auto total = static_cast<int64_t>(result.pairs.size());
  if (total > capacity) {
    result.dropped = total - capacity;
    result.pairs.resize(static_cast<std::size_t>(capacity));
  }
}

void require_capacity(int64_t capacity) {
  require(capacity >= 0, "the collision buffer cannot be negative",
          {.field = "capacity", .value = std::to_string(capacity), .expected = ">= 0"});
}

bool share_index(const std::array<int64_t, 3>& a, const std::array<int64_t, 3>& b) {
  for (int64_t i : a)
    for (int64_t j : b)
      if (i == j) return true;
  return false;
}

}  // namespace

TriangleCollisions find_intersecting_triangles(std::span<const Eigen::Vector3d> vertices,
                                               std::span<const std::array<int64_t, 3>> faces, int64_t capacity,
                                               const CollisionFilter& filter) {
  require_capacity(capacity);
  const std::vector<Triangle> triangles = gather_triangles(vertices, faces);
  std::vector<Box> boxes(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) boxes[f] = bounding_box(triangles[f], 0.0);
  const PairTest keep = [&](int64_t a, int64_t b) {
    const Triangle& ta = triangles[static_cast<std::size_t>(a)];
    const Triangle& tb = triangles[static_cast<std::size_t>(b)];
    if (triangles_share_vertex(ta, tb) || !triangles_intersect(ta, tb)) return false;
    return !filter || filter(a, b);
  };
  TriangleCollisions result;
  result.pairs = collide_boxes(boxes, keep, result.candidates);
  keep_capacity(result, capacity);
  return result;
}

IntersectingTriangleTracker::IntersectingTriangleTracker(std::vector<std::array<int64_t, 3>> faces, double margin)
    : faces_(std::move(faces)), margin_(margin) {
  require(margin > 0 && std::isfinite(margin), "the collision tracker's margin must be positive",
          {.field = "margin", .value = std::to_string(margin), .expected = "> 0 (metres)"});
}

TriangleCollisions IntersectingTriangleTracker::find(std::span<const Eigen::Vector3d> vertices, int64_t capacity,
                                                     const CollisionFilter& filter) {
  require_capacity(capacity);
  const std::vector<Triangle> triangles = gather_triangles(vertices, faces_);
  const auto n = static_cast<Eigen::Index>(vertices.size());
  const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> current(vertices.data()->data(), 3, n);

  // Intersections are invariant under rigid motion, so the cached candidates stay valid while every vertex,
  // after the best rigid alignment onto the cached mesh, is within the margin of its cached position.
  bool valid = reference_.cols() == n && n > 0;
  if (valid) {
    const Eigen::Matrix4d align = Eigen::umeyama(current, reference_, false);
    const Eigen::Matrix3Xd aligned = (align.topLeftCorner<3, 3>() * current).colwise() + align.topRightCorner<3, 1>();
    valid = (aligned - reference_).colwise().norm().maxCoeff() <= margin_;
  }
  if (!valid) {
    reference_ = current;
    std::vector<Box> boxes(triangles.size());
    for (std::size_t f = 0; f < triangles.size(); ++f) boxes[f] = bounding_box(triangles[f], margin_);
    // Faces that share a vertex index always share that vertex's coordinates: never a collision.
    const PairTest distinct = [&](int64_t a, int64_t b) {
      return !share_index(faces_[static_cast<std::size_t>(a)], faces_[static_cast<std::size_t>(b)]);
    };
    int64_t unused = 0;
    candidates_ = collide_boxes(boxes, distinct, unused);
    ++rebuilds_;
  }

  std::vector<Box> boxes(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) boxes[f] = bounding_box(triangles[f], 0.0);
  TriangleCollisions result;
  for (const auto& [a, b] : candidates_) {
    const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
    if (!overlap(boxes[ia], boxes[ib])) continue;
    const Triangle& ta = triangles[ia];
    const Triangle& tb = triangles[ib];
    ++result.candidates;
    if (triangles_share_vertex(ta, tb) || !triangles_intersect(ta, tb)) continue;
    if (filter && !filter(a, b)) continue;
    result.pairs.emplace_back(a, b);
  }
  keep_capacity(result, capacity);
  return result;
}

}  // namespace genzi::lift
