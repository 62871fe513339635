#include "genzi/render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <string>

#include "genzi/core/error.h"
#include "genzi/render/sampling.h"

namespace genzi::render {
namespace {

constexpr int rows_per_tile = 8;
constexpr int max_cull_passes = 16;  // back faces skipped along one ray before giving up (deep stacks of them)

// pyrender's output encoding, linear^(1/2.2), from a table: std::pow for three channels of a million samples is
// ~5% of a frame. The table is indexed by the float's exponent and top 10 mantissa bits and holds the value at
// each bin's centre (relative error < 0.03%, under 0.1 of an 8-bit level); below 2^-24 the output rounds to 0.
class DisplayEncoding {
 public:
  DisplayEncoding() : table_(std::size_t(-min_exponent) << mantissa_bits) {
    for (std::size_t i = 0; i < table_.size(); ++i) {
      const int exponent = int(i >> mantissa_bits) + min_exponent;
      const double mantissa = 1.0 + (double(i & ((1u << mantissa_bits) - 1)) + 0.5) / double(1u << mantissa_bits);
      table_[i] = float(std::pow(std::ldexp(mantissa, exponent), 1.0 / 2.2));
    }
  }
  float operator()(float linear) const {
    if (!(linear >= 0x1p-24f)) return 0.f;  // also NaN
    if (linear >= 1.f) return 1.f;
    const std::uint32_t bits = std::bit_cast<std::uint32_t>(linear);
    const int exponent = int(bits >> 23) - 127;  // -24 .. -1
    return table_[(std::size_t(exponent - min_exponent) << mantissa_bits) | ((bits >> (23 - mantissa_bits)) & ((1u << mantissa_bits) - 1))];
  }

 private:
  static constexpr int mantissa_bits = 10;
  static constexpr int min_exponent = -24;
  std::vector<float> table_;
};

const DisplayEncoding& encode_display() {
  static const DisplayEncoding encoding;
  return encoding;
}
std::uint8_t to_byte(float display) { return std::uint8_t(std::clamp(display, 0.f, 1.f) * 255.f); }

struct SurfacePoint {
  Eigen::Vector3f position;
  Eigen::Vector3f geometric_normal;  // unit, facing the ray's origin
  Eigen::Vector3f shading_normal;    // unit, facing the ray's origin
  Eigen::Vector4f albedo;            // linear (lit) or as stored (flat)
};

class Shader {
 public:
  Shader(const std::vector<const scene::TriangleMesh*>& meshes, const std::vector<Appearance>& appearances,
         const RenderSettings& settings, const geometry::Camera& camera)
      : meshes_(meshes), appearances_(appearances), settings_(settings) {
    to_headlight_ = geometry::normalise_clamped(camera.eye - camera.look_at).cast<float>();
  }

  SurfacePoint surface(const scene::Ray& ray, const scene::Hit& hit) const {
    const scene::TriangleMesh& mesh = *meshes_[hit.geometry];
    const auto& face = mesh.faces[hit.face];
    const float w0 = 1.f - hit.u - hit.v;
    SurfacePoint s;
    s.position = ray.origin + hit.t * ray.direction;
    Eigen::Vector3f ng = hit.normal;
    const float ng_norm = ng.norm();
    ng = ng_norm > 0.f ? Eigen::Vector3f(ng / ng_norm) : Eigen::Vector3f(-ray.direction.normalized());
    if (ng.dot(ray.direction) > 0.f) ng = -ng;
    s.geometric_normal = ng;
    s.shading_normal = ng;
    if (!mesh.normals.empty()) {
      const Eigen::Vector3f n = w0 * mesh.normals[face[0]] + hit.u * mesh.normals[face[1]] + hit.v * mesh.normals[face[2]];
      const float norm = n.norm();
      if (norm > 1e-12f) s.shading_normal = n.dot(ray.direction) > 0.f ? Eigen::Vector3f(-n / norm) : Eigen::Vector3f(n / norm);
    }
    s.albedo = albedo(mesh, hit, w0);
    return s;
  }

  // Linear radiance (lit) or stored colour (flat) of a surface point; `point_shadowed`: the point light is blocked.
  Eigen::Vector3f shade(const SurfacePoint& s, bool point_shadowed) const {
    const Eigen::Vector3f albedo = s.albedo.head<3>();
    if (settings_.no_lighting) return albedo;
    Eigen::Vector3f irradiance =
        settings_.dir_light_color * settings_.dir_light_intensity * std::max(0.f, s.shading_normal.dot(to_headlight_));
    if (settings_.point_light && !point_shadowed) {
      const PointLight& light = *settings_.point_light;
      const Eigen::Vector3f to_light = light.position - s.position;
      const float d2 = std::max(to_light.squaredNorm(), 1e-12f);
      irradiance += light.color * light.intensity / d2 * std::max(0.f, s.shading_normal.dot(to_light / std::sqrt(d2)));
    }
    return albedo.cwiseProduct(irradiance / float(std::numbers::pi) + settings_.ambient_light);
  }

 private:
  Eigen::Vector4f albedo(const scene::TriangleMesh& mesh, const scene::Hit& hit, float w0) const {
    const Appearance& look = appearances_[hit.geometry];
    Eigen::Vector4f color = look.plain_color;
    const scene::Material* material = nullptr;
    if (look.materials && hit.face < mesh.face_material.size()) {
      const std::int32_t m = mesh.face_material[hit.face];
      if (m >= 0 && std::size_t(m) < look.materials->size()) material = &(*look.materials)[m];
    }
    const auto& face = mesh.faces[hit.face];
    if (material) {
      color = material->base_color;
      const int t = material->base_color_texture;
      if (look.textures && t >= 0 && std::size_t(t) < look.textures->size() && !mesh.uvs.empty()) {
        const Eigen::Vector2f uv = w0 * mesh.uvs[face[0]] + hit.u * mesh.uvs[face[1]] + hit.v * mesh.uvs[face[2]];
        color = color.cwiseProduct(sample_texture((*look.textures)[t].image, uv, !settings_.no_lighting));
      }
    }
    if (!mesh.colors.empty()) {
      color = color.cwiseProduct(w0 * mesh.colors[face[0]] + hit.u * mesh.colors[face[1]] + hit.v * mesh.colors[face[2]]);
    }
    return color;
  }

  const std::vector<const scene::TriangleMesh*>& meshes_;
  const std::vector<Appearance>& appearances_;
  const RenderSettings& settings_;
  Eigen::Vector3f to_headlight_;
};

// With culling, a back-facing hit is skipped by casting again just past it, until a front face or nothing is hit.
void skip_back_faces(const scene::RayIndex& index, std::span<const scene::Ray> rays, std::span<scene::Hit> hits) {
  std::vector<std::size_t> pending;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    if (hits[r].hit() && hits[r].normal.dot(rays[r].direction) > 0.f) pending.push_back(r);
  }
  for (int pass = 0; pass < max_cull_passes && !pending.empty(); ++pass) {
    std::vector<scene::Ray> again(pending.size());
    std::vector<scene::Hit> found(pending.size());
    for (std::size_t k = 0; k < pending.size(); ++k) {
      again[k] = rays[pending[k]];
      const float t = hits[pending[k]].t;
      again[k].tnear = std::nextafter(t, std::numeric_limits<float>::infinity()) + 1e-6f * std::max(1.f, t);
    }
    index.intersect(again, found);
    std::vector<std::size_t> still;
    for (std::size_t k = 0; k < pending.size(); ++k) {
      hits[pending[k]] = found[k];
      if (found[k].hit() && found[k].normal.dot(again[k].direction) > 0.f) still.push_back(pending[k]);
    }
    pending.swap(still);
  }
  for (std::size_t r : pending) hits[r] = scene::Hit{};
}

}  // namespace

Renderer::Renderer(const scene::RayIndex& index, std::vector<Appearance> appearances)
    : index_(index), appearances_(std::move(appearances)) {
  require(!appearances_.empty(), "a renderer needs one appearance per geometry", {.field = "appearances"});
  // RayIndex::mesh checks its argument (and builds the error text) on every call: too slow per sample.
  for (std::uint32_t g = 0; g < appearances_.size(); ++g) meshes_.push_back(&index_.mesh(g));
}

RenderOutput Renderer::render(const geometry::Camera& camera, const RenderSettings& settings) const {
  require(camera.width > 0 && camera.height > 0, "image size must be positive",
          {.field = "camera", .value = std::to_string(camera.width) + "x" + std::to_string(camera.height)});
  const SampleGrid grid(settings.samples_per_pixel);
  const int spp = grid.size();
  const int width = camera.width, height = camera.height;
  RenderOutput out{Image8(width, height, 3), Image8(width, height, 1), ImageF(width, height, 1)};
  const geometry::PixelRays pixel_rays(camera);
  const Shader shader(meshes_, appearances_, settings, camera);
  const Eigen::Vector3f bg = settings.bg_color.head<3>();
  const bool lit = !settings.no_lighting;
  const bool shadow_rays = lit && settings.shadows;
  const DisplayEncoding& encode = encode_display();

  auto render_rows = [&](const tbb::blocked_range<int>& rows) {
    const int y0 = rows.begin(), y1 = rows.end();
    const std::size_t count = std::size_t(y1 - y0) * width * spp;
    std::vector<scene::Ray> rays(count);
    std::vector<scene::Hit> hits(count);
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < width; ++x) {
        for (int s = 0; s < spp; ++s) {
          const Eigen::Vector2d offset = grid.offset(s);
          const geometry::CameraRay ray = pixel_rays(x + offset.x(), y + offset.y());
          rays[(std::size_t(y - y0) * width + x) * spp + s] = {ray.origin.cast<float>(), ray.direction.cast<float>(),
                                                               float(camera.znear), float(camera.zfar)};
        }
      }
    }
    index_.intersect(rays, hits);
    if (settings.cull_faces) skip_back_faces(index_, rays, hits);

    std::vector<SurfacePoint> surfaces(count);
    for (std::size_t r = 0; r < count; ++r) {
      if (hits[r].hit()) surfaces[r] = shader.surface(rays[r], hits[r]);
    }
    // Shadow rays towards the point light. The headlight casts none: from the camera it lights exactly what the
    // camera sees, and treated as a light at infinity it would black out any enclosed room (the walls beside and
    // behind the camera block its parallel rays).
    std::vector<std::uint8_t> point_blocked(count, 0);
    if (shadow_rays && settings.point_light) {
      std::vector<scene::Ray> probes;
      std::vector<std::size_t> owners;
      for (std::size_t r = 0; r < count; ++r) {
        if (!hits[r].hit()) continue;
        const SurfacePoint& s = surfaces[r];
        const Eigen::Vector3f origin = s.position + s.geometric_normal * (1e-4f * std::max(1.f, hits[r].t));
        probes.push_back({origin, settings.point_light->position - origin, 0.f, 1.f - 1e-4f});
        owners.push_back(r);
      }
      std::vector<std::uint8_t> blocked(probes.size());
      index_.occluded(probes, blocked);
      for (std::size_t k = 0; k < owners.size(); ++k) point_blocked[owners[k]] = blocked[k];
    }

    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < width; ++x) {
        Eigen::Vector3f display_sum = Eigen::Vector3f::Zero();
        int covered = 0;
        float nearest = std::numeric_limits<float>::infinity();
        for (int s = 0; s < spp; ++s) {
          const std::size_t r = (std::size_t(y - y0) * width + x) * spp + s;
          if (!hits[r].hit()) {
            display_sum += bg;
            continue;
          }
          ++covered;
          nearest = std::min(nearest, hits[r].t);  // t is the depth: camera rays have camera-space z = -1
          const Eigen::Vector3f value = shader.shade(surfaces[r], point_blocked[r] != 0);
          display_sum += lit ? Eigen::Vector3f(encode(value.x()), encode(value.y()), encode(value.z()))
                             : Eigen::Vector3f(value.cwiseMax(0.f).cwiseMin(1.f));
        }
        const Eigen::Vector3f display = display_sum / float(spp);
        for (int c = 0; c < 3; ++c) out.rgb.at(x, y, c) = to_byte(display[c]);
        const bool mask = 2 * covered >= spp;
        out.mask.at(x, y) = mask ? 255 : 0;
        out.depth.at(x, y) = mask ? nearest : 0.f;
      }
    }
  };
  tbb::parallel_for(tbb::blocked_range<int>(0, height, rows_per_tile), render_rows);
  return out;
}

}  // namespace genzi::render
