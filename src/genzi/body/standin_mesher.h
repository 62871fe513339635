#pragma once
// Meshes the stand-in's implicit surface with a dual method (surface nets) on a structured grid that is
// fine only in the hands (GridSpec), evaluated only in the narrow band of blocks the surface can cross.
//
// Each grid cell gets one vertex per surface sheet crossing it (sheets are separated per cell face, with
// the face-centre value deciding the ambiguous faces, so both cells sharing a face agree), and every grid
// edge with a sign change gets the quad of the four cells around it. The result is a closed, consistently
// oriented 2-manifold by construction, whatever the field does between the samples.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <utility>
#include <vector>

namespace genzi::body::standin {

class BodyShape;

struct SurfaceMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;  // counter-clockwise seen from outside
};

// Spacing along one grid axis: `fine` inside the intervals, growing by `grading` per metre of distance from
// them, never above `coarse`.
struct AxisSpacing {
  double coarse = 0.005;
  double fine = 0.005;
  std::vector<std::pair<double, double>> fine_intervals;
  double grading = 0.3;
};

// The grid coordinates along one axis from lo to at least hi.
std::vector<double> axis_coordinates(double lo, double hi, const AxisSpacing& spacing);

// n + 1 coordinates from lo to hi: steps of about `fine` over [a, b] and even steps below and above it.
std::vector<double> refined_coordinates(double lo, double hi, int n, double a, double b, double fine);

// A structured grid that is uniform (`coarse`) over the body and fine in the hands. x is rectilinear (fine
// beyond |x| = hand_x); y and z blend, node by node, from uniform coordinates to ones refined over the
// hand's y and z ranges as |x| goes from hand_x - blend to hand_x, so only the hands pay for the fine
// spacing (a rectilinear grid would refine the whole body's slabs through them).
struct GridSpec {
  Eigen::AlignedBox3d box;  // encloses the surface with a margin
  double coarse = 0.006;
  double hand_x = 0.66, blend = 0.06;
  double fine_x = 0.0025;
  std::pair<double, double> hand_y{0.04, 0.12};
  double fine_y = 0.003;
  std::pair<double, double> hand_z{-0.066, 0.10};
  double fine_z = 0.0025;
};

// The stand-in's grid: the defaults above around the shape's bounds plus 2 cm.
GridSpec standin_grid(const BodyShape& shape);

SurfaceMesh mesh_surface(const BodyShape& shape, const GridSpec& grid);

}  // namespace genzi::body::standin
