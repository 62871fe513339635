#include "genzi/views/select.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <optional>
#include <string>

#include "genzi/core/error.h"
#include "genzi/core/log.h"
#include "genzi/core/progress.h"
#include "genzi/scene/inside_test.h"
#include "genzi/scene/local_patch.h"
#include "genzi/views/candidates.h"
#include "genzi/views/visibility.h"

namespace genzi::views {
namespace {

constexpr double on_surface_tolerance = 0.02;  // m

std::string format_point(const Eigen::Vector3d& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.4g, %.4g, %.4g)", p.x(), p.y(), p.z());
  return text;
}

// Faces near the patch's scale are split to a quarter of its radius, so a patch on a big face has cells as fine
// as a well-subdivided mesh would give and partial occlusion still shows in the ratio.
scene::PatchOptions patch_options(const ViewOptions& options) {
  scene::PatchOptions patch;
  patch.radius = float(options.patch_radius);
  patch.max_edge = float(options.patch_radius / 4.0);
  return patch;
}

ViewSet start_view_set(const scene::Scene& scene, const scene::RayIndex& index, const Eigen::Vector3d& point_file,
                       const ViewOptions& options) {
  ViewSet set;
  set.file_to_world = scene.normalization.file_to_world;
  set.point_file = point_file;
  set.point_world = scene.normalization.to_world(point_file);
  const Eigen::Vector3d& p = set.point_world;
  require(p.allFinite(), "the interaction point is not finite", {.field = "point", .value = format_point(point_file)});

  const double margin = bounds_margin(scene, options);
  const Eigen::Vector3d lo = scene.world_bounds.min.array() - margin;
  const Eigen::Vector3d hi = scene.world_bounds.max.array() + margin;
  if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) {
    throw Error("the interaction point is outside the scene",
                {.file = scene.source_path,
                 .field = "point",
                 .value = format_point(point_file) + " in file coordinates, " + format_point(p) + " m in the world",
                 .expected = "inside the scene's world bounds " + format_point(scene.world_bounds.min) + " .. " +
                             format_point(scene.world_bounds.max) + " m (with a " + std::to_string(margin) +
                             " m margin); the point is in the file's own coordinates and units"});
  }
  // Hand-picked points lie on surfaces (or a little inside soft ones, like a cushion), where a ray starting on a
  // face makes the inside test ambiguous: only a point farther than on_surface_tolerance from every surface can be
  // buried in a solid.
  const bool check_buried = options.sign != scene::SignMethod::none;
  if (check_buried && !index.closest_point(p.cast<float>(), float(on_surface_tolerance)).found() &&
      scene::is_inside(index, p.cast<float>(), float(options.sign_reach), options.sign == scene::SignMethod::rays)) {
    throw Error("the interaction point is inside solid geometry",
                {.file = scene.source_path,
                 .field = "point",
                 .value = format_point(point_file) + " in file coordinates",
                 .expected = "a point in free space, or within " + std::to_string(on_surface_tolerance) +
                             " m of a surface"});
  }
  return set;
}

}  // namespace

std::vector<int> rank_order(const std::vector<double>& ratios) {
  std::vector<int> order(ratios.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ratios[a] < ratios[b]; });
  std::reverse(order.begin(), order.end());
  return order;
}

double bounds_margin(const scene::Scene& scene, const ViewOptions& options) {
  return std::max(options.patch_radius, 0.01 * scene.world_bounds.extent().norm());
}

ViewSet select_views(const scene::Scene& scene, const scene::RayIndex& index, const Eigen::Vector3d& point_file,
                     const ViewOptions& options) {
  ViewSet set = start_view_set(scene, index, point_file, options);
  const Eigen::Vector3d& p = set.point_world;
  const std::optional<scene::LocalPatch> patch = scene::find_local_patch(scene.mesh, p.cast<float>(), patch_options(options));
  if (!patch) {
    throw Error("no surface patch near the interaction point",
                {.file = scene.source_path,
                 .field = "point",
                 .value = format_point(point_file) + " in file coordinates",
                 .expected = "a connected piece of surface within views.patch_radius = " +
                             std::to_string(options.patch_radius) + " m of the point"});
  }
  const std::vector<Candidate> candidates = candidate_eyes(p, patch->normal().cast<double>(), options);
  std::vector<double> ratios(candidates.size(), 0.0);
  {
    Progress progress("ranking views", std::int64_t(candidates.size()));
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      ratios[c] = visibility_ratio(index, *patch, options.camera(candidates[c].eye, p));
      progress.advance();
    }
  }
  const std::vector<int> order = rank_order(ratios);

  int hidden_point = 0;
  for (const int c : order) {
    if (!(ratios[c] > options.min_ratio) || int(set.views.size()) == options.max_views) break;
    const geometry::Camera camera = options.camera(candidates[c].eye, p);
    if (options.require_point_visible && !sees_point(index, camera, p)) {
      ++hidden_point;
      continue;
    }
    set.views.push_back({int(set.views.size()), camera, ratios[c]});
  }
  log::info("views: " + std::to_string(candidates.size()) + " candidates, " + std::to_string(set.views.size()) +
            " kept (patch of " + std::to_string(patch->cells().size()) + " cells, " +
            std::to_string(patch->area()) + " m^2" +
            (hidden_point ? "; " + std::to_string(hidden_point) + " dropped: the point itself is hidden" : "") + ")");
  if (int(set.views.size()) < options.min_views) {
    const double best = order.empty() ? 0.0 : ratios[order.front()];
    throw Error("too few views see the interaction point",
                {.file = scene.source_path,
                 .field = "views.min_views",
                 .value = std::to_string(set.views.size()) + " of " + std::to_string(candidates.size()) +
                          " candidates have a visibility ratio above " + std::to_string(options.min_ratio) +
                          (options.require_point_visible ? " and see the point" : "") + " (best ratio " +
                          std::to_string(best) + ")",
                 .expected = "at least " + std::to_string(options.min_views) +
                             "; the point may be enclosed, or views.min_ratio too strict"});
  }
  return set;
}

ViewSet views_from_eyes(const scene::Scene& scene, const scene::RayIndex& index, const Eigen::Vector3d& point_file,
                        const std::vector<Eigen::Vector3d>& eyes_world, const ViewOptions& options) {
  ViewSet set = start_view_set(scene, index, point_file, options);
  const Eigen::Vector3d& p = set.point_world;
  require(!eyes_world.empty(), "no eyes given", {.field = "eyes", .expected = "at least one eye position"});
  const std::optional<scene::LocalPatch> patch = scene::find_local_patch(scene.mesh, p.cast<float>(), patch_options(options));
  for (std::size_t k = 0; k < eyes_world.size(); ++k) {
    const Eigen::Vector3d& eye = eyes_world[k];
    const double distance = (eye - p).norm();
    require(eye.allFinite() && distance > options.znear, "an eye is at the interaction point (or not finite)",
            {.field = "eyes[" + std::to_string(k) + "]", .value = format_point(eye),
             .expected = "farther than views.znear from the point"});
    View view{int(k), options.camera(eye, p), std::nullopt};
    if (patch) view.visibility_ratio = visibility_ratio(index, *patch, view.camera);
    set.views.push_back(view);
  }
  return set;
}

}  // namespace genzi::views
