#pragma once
// Viewpoint selection around an interaction point (reference spec 2.1-2.3), or cameras at user-given eyes.
//
// Patch geometry: genzi has no separately subdivided scene mesh; the local patch subdivides the faces near the
// point instead (see scene/local_patch.h), on the scene's world mesh.
#include <Eigen/Core>
#include <vector>

#include "genzi/scene/mesh.h"
#include "genzi/scene/ray_index.h"
#include "genzi/views/options.h"
#include "genzi/views/view_set.h"

namespace genzi::views {

// Ranks the candidate eyes by visibility ratio (descending; among equal ratios the higher candidate index first,
// as numpy's reversed argsort), keeps those above min_ratio that see the point itself (unless
// options.require_point_visible is off) and at most max_views. `index` must be built over
// scene.mesh (geometry 0). Throws genzi::Error when the point is outside the scene's bounds, inside solid
// geometry (farther than 2 cm from any surface and inside by scene::is_inside with the SDF's sign rule; not
// checked with sdf.sign: none), has no surface patch, or fewer
// than min_views views see it.
ViewSet select_views(const scene::Scene& scene, const scene::RayIndex& index, const Eigen::Vector3d& point_file,
                     const ViewOptions& options);

// Cameras at the given eyes (world frame), in the given order, all looking at the point: the ranking is skipped.
// Each view still records its visibility ratio when the point has a surface patch. The point is checked as above
// (bounds, inside); an eye at the point itself is an error.
ViewSet views_from_eyes(const scene::Scene& scene, const scene::RayIndex& index, const Eigen::Vector3d& point_file,
                        const std::vector<Eigen::Vector3d>& eyes_world, const ViewOptions& options);

// Candidate positions by ratio, descending; among equal ratios the later candidate first (numpy's argsort of the
// ratios, reversed, as the reference ranks them).
std::vector<int> rank_order(const std::vector<double>& ratios);

// The margin around the scene's world bounds inside which a point is accepted (m).
double bounds_margin(const scene::Scene& scene, const ViewOptions& options);

}  // namespace genzi::views
