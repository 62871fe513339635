// genzi_standin_render OUT_DIR: poses the stand-in body with the SMPL-X forward (body_model.h) in six poses and
// draws each with the project renderer (render/renderer.h) from a front three-quarter and a side view, written
// side by side to OUT_DIR/<pose>.png. A tool for looking at the body (docs/standin/), not part of the library.
#include <torch/types.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "genzi/body/body_model.h"
#include "genzi/body/model_data.h"
#include "genzi/body/standin.h"
#include "genzi/core/config.h"
#include "genzi/core/image.h"
#include "genzi/geometry/camera.h"
#include "genzi/render/appearance.h"
#include "genzi/render/renderer.h"
#include "genzi/render/settings.h"
#include "genzi/scene/mesh.h"
#include "genzi/scene/ray_index.h"

namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr int kViewWidth = 480, kViewHeight = 600;
constexpr double kFovDeg = 30;

Matrix3d rot(const Vector3d& axis, double angle) { return AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }
const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();

// Joint indices (SMPL-X order).
enum { pelvis = 0, l_hip = 1, r_hip = 2, spine1 = 3, l_knee = 4, r_knee = 5, spine2 = 6, l_ankle = 7, r_ankle = 8,
       neck = 12, l_collar = 13, r_collar = 14, head = 15, l_shoulder = 16, r_shoulder = 17, l_elbow = 18, r_elbow = 19 };

// Rotations in SMPL-X's canonical frame (+y up, facing +z, the body's left on +x).
struct NamedPose {
  const char* name;
  std::vector<std::pair<int, Matrix3d>> rotations;
};

std::vector<NamedPose> poses() {
  return {
      {"t_pose", {}},
      {"sitting",
       {{l_hip, rot(X, -1.45)}, {r_hip, rot(X, -1.45)}, {l_knee, rot(X, 1.5)}, {r_knee, rot(X, 1.5)},
        {l_shoulder, rot(Z, -1.2)}, {r_shoulder, rot(Z, 1.2)}, {l_elbow, rot(Y, -0.9)}, {r_elbow, rot(Y, 0.9)}}},
      {"lying",
       {{pelvis, rot(X, -kPi / 2)}, {l_shoulder, rot(Z, -0.9)}, {r_shoulder, rot(Z, 0.9)}, {l_knee, rot(X, 0.25)},
        {r_knee, rot(X, 0.1)}, {l_hip, rot(Z, 0.1)}, {r_hip, rot(Z, -0.1)}}},
      {"walking",
       {{l_hip, rot(X, -0.45)}, {r_hip, rot(X, 0.3)}, {l_knee, rot(X, 0.15)}, {r_knee, rot(X, 0.55)},
        {r_ankle, rot(X, -0.2)}, {l_shoulder, rot(X, 0.35) * rot(Z, -1.3)}, {r_shoulder, rot(X, -0.35) * rot(Z, 1.3)},
        {l_elbow, rot(Y, -0.3)}, {r_elbow, rot(Y, 0.5)}}},
      {"reaching_up",
       {{l_collar, rot(Z, 0.3)}, {r_collar, rot(Z, -0.3)}, {l_shoulder, rot(Z, 1.05)}, {r_shoulder, rot(Z, -1.05)},
        {l_elbow, rot(Y, -0.15)}, {r_elbow, rot(Y, 0.15)},
        {spine2, rot(X, -0.1)}, {neck, rot(X, -0.15)}, {head, rot(X, -0.2)}}},
      {"crouching",
       {{l_hip, rot(X, -2.0) * rot(Z, 0.15)}, {r_hip, rot(X, -2.0) * rot(Z, -0.15)}, {l_knee, rot(X, 2.3)},
        {r_knee, rot(X, 2.3)}, {l_ankle, rot(X, -0.35)}, {r_ankle, rot(X, -0.35)}, {spine1, rot(X, 0.3)},
        {spine2, rot(X, 0.2)}, {l_shoulder, rot(Y, -1.2)}, {r_shoulder, rot(Y, 1.2)}, {l_elbow, rot(Y, -0.4)},
        {r_elbow, rot(Y, 0.4)}}},
  };
}

// The pose's global_orient (joint 0) and body_pose (joints 1..21) as axis-angle; hands stay at zero PCA
// coefficients, which is smplx's relaxed mean hand (flat_hand_mean = false).
genzi::body::BodyParams body_params(const NamedPose& pose) {
  at::Tensor aa = torch::zeros({22, 3}, torch::kFloat64);
  for (const auto& [joint, r] : pose.rotations) {
    const AngleAxisd a(r);
    const Vector3d v = a.angle() * a.axis();
    for (int k = 0; k < 3; ++k) aa[joint][k] = v[k];
  }
  genzi::body::BodyParams params;
  params.global_orient = aa.slice(0, 0, 1).reshape({1, 3});
  params.body_pose = aa.slice(0, 1, 22).reshape({1, 63});
  return params;
}

// SMPL-X's +y-up canonical frame to the world's +z up: (x, y, z) -> (x, -z, y), so the body faces -y.
genzi::scene::TriangleMesh world_mesh(const at::Tensor& vertices, const at::Tensor& faces) {
  const at::Tensor v = vertices.to(torch::kFloat64).contiguous(), f = faces.to(torch::kInt64).contiguous();
  const double* vp = v.data_ptr<double>();
  const int64_t* fp = f.data_ptr<int64_t>();
  genzi::scene::TriangleMesh mesh;
  mesh.positions.resize(static_cast<std::size_t>(v.size(0)));
  for (std::size_t i = 0; i < mesh.positions.size(); ++i)
    mesh.positions[i] = {float(vp[3 * i]), float(-vp[3 * i + 2]), float(vp[3 * i + 1])};
  mesh.faces.resize(static_cast<std::size_t>(f.size(0)));
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    mesh.faces[i] = {std::uint32_t(fp[3 * i]), std::uint32_t(fp[3 * i + 1]), std::uint32_t(fp[3 * i + 2])};
  return mesh;
}

// A camera at `yaw` degrees about +z from the body's front (-y), a little above, framing the whole box.
genzi::geometry::Camera view(const genzi::scene::AxisBox& box, double yaw_deg) {
  const Vector3d centre = 0.5 * (box.min + box.max), size = box.extent();
  const double distance = 1.25 * size.maxCoeff() / (2 * std::tan(0.5 * kFovDeg * kPi / 180)) + 0.5 * size.y();
  const double yaw = yaw_deg * kPi / 180, pitch = 0.12;
  genzi::geometry::Camera camera;
  camera.eye = centre + distance * Vector3d(std::sin(yaw) * std::cos(pitch), -std::cos(yaw) * std::cos(pitch), std::sin(pitch));
  camera.look_at = centre;
  camera.up = Z;
  camera.fov_deg = kFovDeg;
  camera.width = kViewWidth;
  camera.height = kViewHeight;
  camera.znear = 0.1;
  camera.zfar = 2 * distance + size.norm();
  return camera;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path out_dir = argv[1];
    std::filesystem::create_directories(out_dir);
    const genzi::body::BodyModel body(genzi::body::model_data_from_npz(
        genzi::body::make_standin_model(), "standin", {.dtype = torch::kFloat64}));

    // The default headlight alone (intensity 5) saturates a light albedo and leaves only the silhouette shaded,
    // so it is dimmed to 0.6 * albedo * cos and a point light from above and in front brings out the shape.
    genzi::render::RenderSettings settings = genzi::render::RenderSettings::from_config(genzi::Config::defaults());
    settings.bg_color = {0.92f, 0.92f, 0.92f, 0.f};
    settings.dir_light_intensity = 0.6f * float(kPi);
    settings.ambient_light = {0.06f, 0.06f, 0.06f};
    const auto skin = genzi::render::Appearance::plain({0.72f, 0.45f, 0.33f});

    for (const NamedPose& pose : poses()) {
      const genzi::body::BodyOutput posed = body.forward(body_params(pose));
      const genzi::scene::TriangleMesh mesh = world_mesh(posed.vertices[0], body.faces());
      const genzi::scene::RayIndex index(mesh);
      const genzi::render::Renderer renderer(index, {skin});
      const genzi::scene::AxisBox box = genzi::scene::bounds(mesh);
      const Vector3d key_offset(1.5, -2.5, 3.0);  // front left and above the body's centre
      genzi::render::PointLight key;
      key.position = (0.5 * (box.min + box.max) + key_offset).cast<float>();
      key.intensity = 0.5f * float(kPi * key_offset.squaredNorm());  // albedo * 0.5 * cos at the centre
      settings.point_light = key;

      genzi::Image8 image(2 * kViewWidth, kViewHeight, 3);
      for (int v = 0; v < 2; ++v) {
        const genzi::Image8 rgb = renderer.render(view(box, v == 0 ? 30.0 : 90.0), settings).rgb;
        for (int y = 0; y < kViewHeight; ++y)
          std::copy_n(&rgb.at(0, y), 3 * kViewWidth, &image.at(v * kViewWidth, y));
      }
      cv::Mat canvas(image.height, image.width, CV_8UC3, image.data.data());  // shares the pixels
      cv::putText(canvas, std::string("genzi stand-in body: ") + pose.name, {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                  cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
      const std::filesystem::path path = out_dir / (std::string(pose.name) + ".png");
      genzi::write_image(path, image);
      std::printf("%s\n", path.string().c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "genzi_standin_render: %s\n", e.what());
    return 1;
  }
  return 0;
}
