// RayIndex on Embree 3. Embree is a C API with sticky error codes; every handle is owned by an RAII wrapper and
// every error reported through the device callback becomes a genzi::Error at the next check.
#include "genzi/scene/ray_index.h"

#include <Eigen/Geometry>
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <new>
#include <string>
#include <tuple>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/scene/closest_point_triangle.h"
#include "genzi/scene/embree_handles.h"

namespace genzi::scene {
namespace {


const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised";
}

// Packets of 16 rays; a TBB task takes several packets so the scheduling cost stays small against traversal.
constexpr std::size_t packet_size = 16;
constexpr std::size_t packets_per_task = 8;

}  // namespace

struct RayIndex::Impl {
  // Embree calls this from whatever thread hit the error; it must not throw across the C boundary, so the first
  // error is kept and raised by check().
  std::mutex error_mutex;
  std::atomic<bool> failed{false};
  std::string first_error;

  EmbreeDevice device;
  EmbreeScene scene;
  std::vector<const TriangleMesh*> meshes;

  static void on_error(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard lock(self->error_mutex);
    if (!self->failed.exchange(true)) {
      self->first_error = std::string(error_name(code)) + (message ? std::string(": ") + message : std::string());
    }
  }

  void check(const char* during) {
    if (!failed.load(std::memory_order_relaxed)) return;
    std::lock_guard lock(error_mutex);
    throw Error(std::string("Embree failed during ") + during + ": " + first_error, {.field = "embree"});
  }

  void add_mesh(const TriangleMesh& mesh, unsigned geometry_id) {
    const std::size_t num_vertices = mesh.positions.size();
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      for (std::uint32_t v : mesh.faces[f]) {
        if (v >= num_vertices) {
          throw Error("face refers to a vertex that does not exist",
                      {.field = "mesh " + std::to_string(geometry_id) + " face " + std::to_string(f),
                       .value = "vertex " + std::to_string(v),
                       .expected = "< " + std::to_string(num_vertices)});
        }
      }
    }
    // Embree gives no primitive for an empty mesh; skipping it keeps the other geometry ids equal to their
    // position in the input.
    if (mesh.faces.empty()) return;

    EmbreeGeometry geometry(rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
    check("geometry creation");
    // Copies into Embree-owned buffers: Embree reads vertices with 16-byte loads and needs padding after the
    // last one, which a std::vector<Vector3f> does not promise.
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0,
                                                                 RTC_FORMAT_FLOAT3, 3 * sizeof(float), num_vertices));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0,
                                                                   RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                                   mesh.faces.size()));
    check("buffer allocation");
    for (std::size_t i = 0; i < num_vertices; ++i) {
      for (int c = 0; c < 3; ++c) vertices[3 * i + c] = mesh.positions[i][c];
    }
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      for (int c = 0; c < 3; ++c) indices[3 * f + c] = mesh.faces[f][c];
    }
    rtcSetGeometryBuildQuality(geometry.get(), RTC_BUILD_QUALITY_MEDIUM);
    rtcCommitGeometry(geometry.get());
    rtcAttachGeometryByID(scene.get(), geometry.get(), geometry_id);
    check("geometry commit");
  }

  Eigen::Vector3f face_normal(std::uint32_t geometry, std::uint32_t face) const {
    const TriangleMesh& mesh = *meshes[geometry];
    const auto& f = mesh.faces[face];
    const Eigen::Vector3f& a = mesh.positions[f[0]];
    return (mesh.positions[f[1]] - a).cross(mesh.positions[f[2]] - a);
  }
};

namespace {

struct PointQueryState {
  const std::vector<const TriangleMesh*>* meshes;
  ClosestPoint result;
};

// Called by Embree for every triangle whose bounds touch the query sphere. Shrinking the radius to the best
// distance so far prunes the rest of the traversal, which is what makes truncated queries cheap.
bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<PointQueryState*>(args->userPtr);
  const TriangleMesh& mesh = *(*state->meshes)[args->geomID];
  const auto& face = mesh.faces[args->primID];
  const Eigen::Vector3f p(args->query->x, args->query->y, args->query->z);
  const Eigen::Vector3f q = closest_point_on_triangle(p, mesh.positions[face[0]], mesh.positions[face[1]],
                                                      mesh.positions[face[2]]);
  const float distance = (q - p).norm();
  if (distance > args->query->radius) return false;
  state->result.face = args->primID;
  state->result.geometry = args->geomID;
  state->result.distance = distance;
  state->result.point = q;
  args->query->radius = distance;
  return true;
}

void set_ray(RTCRayHit16& packet, int lane, const Ray& ray) {
  packet.ray.org_x[lane] = ray.origin.x();
  packet.ray.org_y[lane] = ray.origin.y();
  packet.ray.org_z[lane] = ray.origin.z();
  packet.ray.dir_x[lane] = ray.direction.x();
  packet.ray.dir_y[lane] = ray.direction.y();
  packet.ray.dir_z[lane] = ray.direction.z();
  packet.ray.tnear[lane] = ray.tnear;
  packet.ray.tfar[lane] = ray.tfar;
  packet.ray.time[lane] = 0.f;
  packet.ray.mask[lane] = 0xFFFFFFFFu;
  packet.ray.id[lane] = static_cast<unsigned>(lane);
  packet.ray.flags[lane] = 0;
  packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
  packet.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
  packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

RayIndex::RayIndex(std::span<const TriangleMesh* const> meshes) : impl_(std::make_unique<Impl>()) {
  Impl& impl = *impl_;
  impl.device.reset(rtcNewDevice(nullptr));
  if (!impl.device) {
    throw Error(std::string("cannot create the Embree device: ") + error_name(rtcGetDeviceError(nullptr)),
                {.field = "embree"});
  }
  rtcSetDeviceErrorFunction(impl.device.get(), &Impl::on_error, &impl);
  impl.scene.reset(rtcNewScene(impl.device.get()));
  impl.check("scene creation");
  // ROBUST: no precision-reducing shortcuts, so rays through shared edges and vertices do not slip through
  // (the sign of the SDF counts crossings). MEDIUM builds 4x faster than HIGH at 1 M triangles and
  // traverses almost as fast for our query counts.
  // CONTEXT_FILTER_FUNCTION: all_hits() collects every crossing through a filter on its intersect context.
  rtcSetSceneFlags(impl.scene.get(), RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(impl.scene.get(), RTC_BUILD_QUALITY_MEDIUM);
  impl.meshes.reserve(meshes.size());
  for (std::size_t g = 0; g < meshes.size(); ++g) {
    require(meshes[g] != nullptr, "null mesh pointer", {.field = "meshes[" + std::to_string(g) + "]"});
    impl.meshes.push_back(meshes[g]);
    impl.add_mesh(*meshes[g], static_cast<unsigned>(g));
  }
  rtcCommitScene(impl.scene.get());
  impl.check("scene build");
}

RayIndex::RayIndex(const TriangleMesh& mesh) : RayIndex(std::span<const TriangleMesh* const>(std::array{&mesh})) {}

RayIndex::~RayIndex() = default;
RayIndex::RayIndex(RayIndex&&) noexcept = default;
RayIndex& RayIndex::operator=(RayIndex&&) noexcept = default;

Hit RayIndex::intersect(const Ray& ray) const {
  Hit hit;
  intersect(std::span<const Ray>(&ray, 1), std::span<Hit>(&hit, 1));
  return hit;
}

bool RayIndex::occluded(const Ray& ray) const {
  std::uint8_t result = 0;
  occluded(std::span<const Ray>(&ray, 1), std::span<std::uint8_t>(&result, 1));
  return result != 0;
}

namespace {

// Traces `rays` in packets of 16, in parallel for large batches. For each packet, trace(packet, valid, context,
// first, count) runs the Embree query on a packet filled from rays[first, first + count) (unused lanes invalid).
template <class TracePacket>
void for_each_packet(std::span<const Ray> rays, const TracePacket& trace) {
  const std::size_t num_packets = (rays.size() + packet_size - 1) / packet_size;
  auto trace_range = [&](const tbb::blocked_range<std::size_t>& range) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    for (std::size_t p = range.begin(); p != range.end(); ++p) {
      const std::size_t first = p * packet_size;
      const int count = static_cast<int>(std::min(packet_size, rays.size() - first));
      RTCRayHit16 packet;
      alignas(64) int valid[packet_size];
      for (int lane = 0; lane < static_cast<int>(packet_size); ++lane) {
        valid[lane] = lane < count ? -1 : 0;
        set_ray(packet, lane, rays[first + std::min(lane, count - 1)]);
      }
      trace(packet, valid, context, first, count);
    }
  };
  if (num_packets <= packets_per_task) {
    trace_range(tbb::blocked_range<std::size_t>(0, num_packets));
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_packets, packets_per_task), trace_range);
  }
}

}  // namespace

void RayIndex::intersect(std::span<const Ray> rays, std::span<Hit> hits) const {
  if (rays.size() != hits.size()) {
    throw Error("rays and hits differ in length",
                {.field = "hits", .value = std::to_string(hits.size()), .expected = std::to_string(rays.size())});
  }
  RTCScene scene = impl_->scene.get();
  for_each_packet(rays, [&](RTCRayHit16& packet, int* valid, RTCIntersectContext& context, std::size_t first, int count) {
    rtcIntersect16(valid, scene, &context, &packet);
    for (int lane = 0; lane < count; ++lane) {
      Hit& hit = hits[first + lane];
      hit = Hit{};
      if (packet.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
      hit.geometry = packet.hit.geomID[lane];
      hit.face = packet.hit.primID[lane];
      hit.t = packet.ray.tfar[lane];
      hit.u = packet.hit.u[lane];
      hit.v = packet.hit.v[lane];
      hit.normal = impl_->face_normal(hit.geometry, hit.face);
    }
  });
  impl_->check("intersect");
}

namespace {

// The intersect context of one all_hits ray: Embree hands the context back to the filter, which records the
// candidate hit and rejects it, so traversal goes on to every other triangle the ray crosses.
struct AllHitsContext {
  RTCIntersectContext base;  // first member: Embree's pointer to it is a pointer to this
  std::vector<Hit>* hits;
  bool out_of_memory = false;  // nothing may throw through Embree's traversal; reported after it
};

void record_and_reject(const RTCFilterFunctionNArguments* args) {
  auto* context = reinterpret_cast<AllHitsContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    Hit hit;
    hit.geometry = RTCHitN_geomID(args->hit, args->N, i);
    hit.face = RTCHitN_primID(args->hit, args->N, i);
    hit.t = RTCRayN_tfar(args->ray, args->N, i);
    hit.u = RTCHitN_u(args->hit, args->N, i);
    hit.v = RTCHitN_v(args->hit, args->N, i);
    try {
      context->hits->push_back(hit);
    } catch (const std::bad_alloc&) {
      context->out_of_memory = true;
    }
    args->valid[i] = 0;
  }
}

}  // namespace

std::vector<std::vector<Hit>> RayIndex::all_hits(std::span<const Ray> rays) const {
  std::vector<std::vector<Hit>> out(rays.size());
  RTCScene scene = impl_->scene.get();
  std::atomic<bool> out_of_memory{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
    AllHitsContext context{};
    rtcInitIntersectContext(&context.base);
    context.base.filter = &record_and_reject;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::vector<Hit>& hits = out[i];
      context.hits = &hits;
      RTCRayHit query{};
      const Ray& ray = rays[i];
      query.ray.org_x = ray.origin.x();
      query.ray.org_y = ray.origin.y();
      query.ray.org_z = ray.origin.z();
      query.ray.dir_x = ray.direction.x();
      query.ray.dir_y = ray.direction.y();
      query.ray.dir_z = ray.direction.z();
      query.ray.tnear = ray.tnear;
      query.ray.tfar = ray.tfar;
      query.ray.mask = 0xFFFFFFFFu;
      query.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      query.hit.primID = RTC_INVALID_GEOMETRY_ID;
      query.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context.base, &query);
      if (context.out_of_memory) out_of_memory = true;
      // By t, then by triangle, so that a triangle Embree reported twice (it may sit in two leaves) is dropped.
      std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
        return std::tie(a.t, a.geometry, a.face) < std::tie(b.t, b.geometry, b.face);
      });
      hits.erase(std::unique(hits.begin(), hits.end(),
                             [](const Hit& a, const Hit& b) { return a.geometry == b.geometry && a.face == b.face && a.t == b.t; }),
                 hits.end());
      for (Hit& hit : hits) hit.normal = impl_->face_normal(hit.geometry, hit.face);
    }
  });
  impl_->check("all_hits");
  require(!out_of_memory, "out of memory while collecting ray hits",
          {.field = "all_hits", .value = std::to_string(rays.size()) + " rays"});
  return out;
}

void RayIndex::occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
  if (rays.size() != occluded.size()) {
    throw Error("rays and results differ in length", {.field = "occluded", .value = std::to_string(occluded.size()),
                                                      .expected = std::to_string(rays.size())});
  }
  RTCScene scene = impl_->scene.get();
  for_each_packet(rays, [&](RTCRayHit16& packet, int* valid, RTCIntersectContext& context, std::size_t first, int count) {
    rtcOccluded16(valid, scene, &context, &packet.ray);
    // Embree marks an occluded ray by setting tfar to -inf.
    for (int lane = 0; lane < count; ++lane) occluded[first + lane] = packet.ray.tfar[lane] < 0.f ? 1 : 0;
  });
  impl_->check("occluded");
}

ClosestPoint RayIndex::closest_point(const Eigen::Vector3f& point, float radius) const {
  // Hot path: the error context is only built when the check fails.
  if (!(radius >= 0.f)) {
    throw Error("closest-point radius must not be negative",
                {.field = "radius", .value = std::to_string(radius), .expected = ">= 0"});
  }
  RTCPointQuery query;
  query.x = point.x();
  query.y = point.y();
  query.z = point.z();
  query.time = 0.f;
  query.radius = radius;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  PointQueryState state{&impl_->meshes, {}};
  rtcPointQuery(impl_->scene.get(), &query, &context, &closest_point_callback, &state);
  impl_->check("closest-point query");
  return state.result;
}

const TriangleMesh& RayIndex::mesh(std::uint32_t geometry) const {
  if (geometry >= impl_->meshes.size()) {
    throw Error("no such geometry in the ray index", {.field = "geometry", .value = std::to_string(geometry),
                                                      .expected = "< " + std::to_string(impl_->meshes.size())});
  }
  return *impl_->meshes[geometry];
}

}  // namespace genzi::scene
