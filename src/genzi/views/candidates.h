#pragma once
// Candidate viewpoints (reference spec 2.2): Fibonacci-sphere directions in a low elevation band, optionally within
// a cone around the surface normal at the point.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "genzi/views/options.h"

namespace genzi::views {

// N unit directions: y = 1 - 2i/(N-1), r = sqrt(1 - y^2), theta = i * pi * (sqrt(5) - 1), (r cos, y, r sin).
std::vector<Eigen::Vector3d> fibonacci_sphere(int n);

struct Candidate {
  int index = 0;  // position on the Fibonacci sphere: the tie-break of the ranking
  Eigen::Vector3d direction;
  Eigen::Vector3d eye;
};

// The candidates around `point`, in sphere order: angle to up strictly inside (90 - max_elevation, 90 -
// min_elevation) degrees and, when use_at_normal and a normal is given, angle to it below normal_cone_deg.
// Eyes are point + distance * direction.
std::vector<Candidate> candidate_eyes(const Eigen::Vector3d& point, const std::optional<Eigen::Vector3d>& normal,
                                      const ViewOptions& options);

}  // namespace genzi::views
