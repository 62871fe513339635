#include "genzi/render/appearance.h"

#include <array>
#include <cmath>

#include "genzi/core/color.h"

namespace genzi::render {
namespace {

const std::array<float, 256>& srgb_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = srgb_to_linear(float(i) / 255.f);
    return t;
  }();
  return table;
}

Eigen::Vector4f texel(const Image8& image, int x, int y, bool decode) {
  const std::uint8_t* p = &image.data[(std::size_t(y) * image.width + x) * image.channels];
  const auto& table = srgb_table();
  auto value = [&](int c) { return decode ? table[p[c]] : float(p[c]) / 255.f; };
  switch (image.channels) {
    case 1: return {value(0), value(0), value(0), 1.f};
    case 2: return {value(0), value(0), value(0), float(p[1]) / 255.f};
    case 3: return {value(0), value(1), value(2), 1.f};
    default: return {value(0), value(1), value(2), float(p[3]) / 255.f};  // alpha is never sRGB-encoded
  }
}

int wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

}  // namespace

Appearance Appearance::of_scene(const scene::Scene& scene) {
  Appearance a;
  a.materials = &scene.materials;
  a.textures = &scene.textures;
  return a;
}

Appearance Appearance::plain(const Eigen::Vector3f& color) {
  Appearance a;
  a.plain_color = {color.x(), color.y(), color.z(), 1.f};
  return a;
}

Eigen::Vector4f sample_texture(const Image8& texture, const Eigen::Vector2f& uv, bool decode) {
  if (texture.empty() || texture.width <= 0 || texture.height <= 0 || texture.channels <= 0) return Eigen::Vector4f::Ones();
  // Texel centres sit at half-integer positions, as in OpenGL.
  const float x = uv.x() * float(texture.width) - 0.5f;
  const float y = uv.y() * float(texture.height) - 0.5f;
  if (!std::isfinite(x) || !std::isfinite(y)) return Eigen::Vector4f::Ones();
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  // Reduce before converting to int so huge coordinates (tiled UVs) cannot overflow.
  const int x0 = wrap(int(std::fmod(fx, float(texture.width))), texture.width);
  const int y0 = wrap(int(std::fmod(fy, float(texture.height))), texture.height);
  const int x1 = wrap(x0 + 1, texture.width), y1 = wrap(y0 + 1, texture.height);
  const Eigen::Vector4f top = (1.f - ax) * texel(texture, x0, y0, decode) + ax * texel(texture, x1, y0, decode);
  const Eigen::Vector4f bottom = (1.f - ax) * texel(texture, x0, y1, decode) + ax * texel(texture, x1, y1, decode);
  return (1.f - ay) * top + ay * bottom;
}

}  // namespace genzi::render
