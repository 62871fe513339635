#include "genzi/body/standin_surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "genzi/body/standin_decimate.h"
#include "genzi/body/standin_refine.h"
#include "genzi/body/vertex_joints.h"
#include "genzi/body/standin_shape.h"

namespace genzi::body::standin {
namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;

struct SizeZone {
  AlignedBox3d box;
  double size;
};

// Regions that need detail, each with its edge length; the size grows by kGrading per metre outside them.
constexpr double kBodyEdge = 0.024;
constexpr double kGrading = 0.35;

const std::vector<SizeZone>& zones() {
  static const std::vector<SizeZone> z = [] {
    std::vector<SizeZone> out;
    for (const double s : {1.0, -1.0}) {
      auto box = [s](Vector3d a, Vector3d b) {
        a.x() *= s;
        b.x() *= s;
        return AlignedBox3d(a.cwiseMin(b), a.cwiseMax(b));
      };
      out.push_back({box({0.69, 0.0, -0.1}, {0.95, 0.2, 0.12}), 0.0062});       // hand
      out.push_back({box({0.06, 0.27, -0.03}, {0.10, 0.34, 0.015}), 0.009});    // ear
      out.push_back({box({0.06, -1.29, 0.10}, {0.16, -1.22, 0.20}), 0.010});    // toes
    }
    out.push_back({AlignedBox3d(Vector3d(-0.06, 0.20, 0.05), Vector3d(0.06, 0.36, 0.14)), 0.0085});  // face
    return out;
  }();
  return z;
}

}  // namespace

double target_edge_length(const Vector3d& p) {
  double size = kBodyEdge;
  for (const SizeZone& zone : zones()) size = std::min(size, zone.size + kGrading * zone.box.exteriorDistance(p));
  return size;
}

SurfaceMesh build_surface(const BodyShape& shape) {
  SurfaceMesh mesh = mesh_surface(shape, standin_grid(shape));
  DecimateOptions options;
  options.target_edge = target_edge_length;
  decimate(mesh, options);
  const auto project = [&shape](const Vector3d& p) { return shape.project(p); };
  relax(mesh, 4, project);
  for (Vector3d& v : mesh.vertices) v = project(v);
  split_to_vertex_count(mesh, int(kSmplxVertexCount), project);
  return mesh;
}

}  // namespace genzi::body::standin
