#include "genzi/scene/inside_test.h"

#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "genzi/core/error.h"
#include "genzi/scene/line_crossings.h"

namespace genzi::scene {

struct InsideTest::Impl {
  const RayIndex* index;
  float reach;
  bool winding;
  std::mutex mutex;  // guards the lazily filled component labels
  detail::ComponentMap components;

  Impl(const RayIndex& index_, float reach_, bool winding_)
      : index(&index_), reach(reach_), winding(winding_), components(index_) {}
};

InsideTest::InsideTest(const RayIndex& index, float reach, bool winding) {
  require(reach > 0.f && std::isfinite(reach), "the inside-test reach must be a positive length",
          {.field = "reach", .value = std::to_string(reach), .expected = "> 0 (metres)"});
  impl_ = std::make_unique<Impl>(index, reach, winding);
}
InsideTest::~InsideTest() = default;
InsideTest::InsideTest(InsideTest&&) noexcept = default;
InsideTest& InsideTest::operator=(InsideTest&&) noexcept = default;

float InsideTest::reach() const { return impl_->reach; }

bool InsideTest::inside(const Eigen::Vector3f& point) const {
  std::uint8_t result = 0;
  inside(std::span<const Eigen::Vector3f>(&point, 1), std::span<std::uint8_t>(&result, 1));
  return result != 0;
}

void InsideTest::inside(std::span<const Eigen::Vector3f> points, std::span<std::uint8_t> inside) const {
  require(points.size() == inside.size(), "points and results differ in length",
          {.field = "inside", .value = std::to_string(inside.size()), .expected = std::to_string(points.size())});
  const float reach = impl_->reach;
  // Three lines through each point, from reach before it to reach after it, so the point sits at t = reach.
  std::vector<Ray> lines(3 * points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3f axis = Eigen::Vector3f::Unit(a);
      lines[3 * i + a] = Ray{.origin = points[i] - reach * axis, .direction = axis, .tnear = 0.f, .tfar = 2 * reach};
    }
  }
  detail::LineCrossings crossings;
  {
    std::lock_guard lock(impl_->mutex);
    crossings = detail::trace_lines(*impl_->index, impl_->components, lines);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    inside[i] = detail::inside_vote({crossings.line(3 * i), crossings.line(3 * i + 1), crossings.line(3 * i + 2)},
                                    {reach, reach, reach}, reach, impl_->winding)
                    ? 1
                    : 0;
  }
}

bool is_inside(const RayIndex& index, const Eigen::Vector3f& point, float reach, bool winding) {
  return InsideTest(index, reach, winding).inside(point);
}

}  // namespace genzi::scene
