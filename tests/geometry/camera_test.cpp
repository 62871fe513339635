#include "genzi/geometry/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace genzi::geometry {
namespace {

Camera oblique_camera() {
  Camera camera;
  camera.eye = {1.5, -2.0, 1.2};
  camera.look_at = {0.2, 0.3, 0.5};
  camera.up = {0, 0, 1};
  camera.fov_deg = 60.0;
  camera.width = 640;
  camera.height = 480;
  return camera;
}

TEST(Camera, WorldToCameraMatchesTheReferenceFormulaOnAHandComputedCase) {
  // Eye on the -y axis looking at the origin with z up: z_c = (0,-1,0), x_c = up x z_c = (1,0,0),
  // y_c = z_c x x_c = (0,0,1). So V maps world (x, y, z) to camera (x, z, -y - 3).
  Camera camera;
  camera.eye = {0, -3, 0};
  camera.look_at = {0, 0, 0};
  camera.up = {0, 0, 1};
  Eigen::Matrix4d expected;
  expected << 1, 0, 0, 0,
              0, 0, 1, 0,
              0, -1, 0, -3,
              0, 0, 0, 1;
  EXPECT_TRUE(camera.world_to_camera().isApprox(expected, 1e-12)) << camera.world_to_camera();
  EXPECT_TRUE((camera.camera_to_world() * camera.world_to_camera()).isApprox(Eigen::Matrix4d::Identity(), 1e-12));

  // The general case, built term by term from spec 2.4.
  const Camera oblique = oblique_camera();
  const Eigen::Vector3d z = (oblique.eye - oblique.look_at).normalized();
  const Eigen::Vector3d x = oblique.up.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
  r.block<1, 3>(0, 0) = x.transpose();
  r.block<1, 3>(1, 0) = y.transpose();
  r.block<1, 3>(2, 0) = z.transpose();
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.block<3, 1>(0, 3) = -oblique.eye;
  EXPECT_TRUE(oblique.world_to_camera().isApprox(r * t, 1e-12));
  // The camera looks along its -z axis: the target lies on the negative z axis of the camera frame.
  const Eigen::Vector4d target = oblique.world_to_camera() * oblique.look_at.homogeneous();
  EXPECT_NEAR(target.x(), 0.0, 1e-12);
  EXPECT_NEAR(target.y(), 0.0, 1e-12);
  EXPECT_NEAR(target.z(), -(oblique.eye - oblique.look_at).norm(), 1e-12);
}

TEST(Camera, ProjectionIsPyrendersMatrix) {
  Camera camera;  // 512 x 512, 60 deg, 0.1 .. 20 as in the reference
  const double t = std::tan(M_PI / 6.0);
  const Eigen::Matrix4d p = camera.projection();
  EXPECT_NEAR(p(0, 0), 1.0 / t, 1e-12);
  EXPECT_NEAR(p(1, 1), 1.0 / t, 1e-12);
  EXPECT_NEAR(p(2, 2), 20.1 / -19.9, 1e-12);
  EXPECT_NEAR(p(2, 3), 2.0 * 20.0 * 0.1 / -19.9, 1e-12);
  EXPECT_EQ(p(3, 2), -1.0);
  EXPECT_EQ(p(3, 3), 0.0);
  EXPECT_EQ(p(0, 2), 0.0);
  // A point on the near plane maps to ndc z = -1, one on the far plane to +1.
  camera.eye = {0, 0, 0};
  camera.look_at = {0, 1, 0};
  for (const auto& [depth, ndc_z] : {std::pair{0.1, -1.0}, std::pair{20.0, 1.0}}) {
    const Eigen::Vector4d clip = p * camera.world_to_camera() * Eigen::Vector4d(0, depth, 0, 1);
    EXPECT_NEAR(clip.z() / clip.w(), ndc_z, 1e-9);
  }
}

TEST(Camera, ProjectsTheTargetToTheImageCentreAndImageUpIsWorldUp) {
  const Camera camera = oblique_camera();
  const Eigen::Vector2d centre = camera.project(camera.look_at);
  EXPECT_NEAR(centre.x(), 320.0, 1e-9);
  EXPECT_NEAR(centre.y(), 240.0, 1e-9);
  // A point above the target appears above the centre (smaller v): y points down in the image.
  EXPECT_LT(camera.project(camera.look_at + Eigen::Vector3d(0, 0, 0.1)).y(), 240.0);
  EXPECT_NEAR(camera.depth(camera.look_at), (camera.eye - camera.look_at).norm(), 1e-12);
}

TEST(Camera, PixelRayInvertsProjectAndItsParameterIsDepth) {
  const Camera camera = oblique_camera();
  const PixelRays rays(camera);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(639.5, 10.25), Eigen::Vector2d(123.0, 400.75)}) {
    for (const double depth : {0.3, 2.0, 7.5}) {
      const CameraRay ray = camera.pixel_ray(pixel.x(), pixel.y());
      const Eigen::Vector3d point = ray.origin + depth * ray.direction;
      EXPECT_NEAR(camera.depth(point), depth, 1e-9);
      const Eigen::Vector2d back = camera.project(point);
      EXPECT_NEAR(back.x(), pixel.x(), 1e-8);
      EXPECT_NEAR(back.y(), pixel.y(), 1e-8);
      const CameraRay cached = rays(pixel.x(), pixel.y());
      EXPECT_TRUE(cached.direction.isApprox(ray.direction, 1e-12));
    }
  }
  // Round trip the other way: a world point's pixel ray passes through it.
  const Eigen::Vector3d world(0.7, 0.1, 0.9);
  const Eigen::Vector2d uv = camera.project(world);
  const CameraRay ray = camera.pixel_ray(uv.x(), uv.y());
  const Eigen::Vector3d through = ray.origin + camera.depth(world) * ray.direction;
  EXPECT_LT((through - world).norm(), 1e-9);
}

TEST(Camera, IntrinsicsAgreeWithTheProjection) {
  const Camera camera = oblique_camera();
  const Eigen::Matrix3d k = camera.intrinsics();
  EXPECT_NEAR(k(0, 0), 240.0 / std::tan(M_PI / 6.0), 1e-9);
  EXPECT_EQ(k(0, 0), k(1, 1));
  EXPECT_EQ(k(0, 2), 320.0);
  EXPECT_EQ(k(1, 2), 240.0);
  const Eigen::Matrix4d v = camera.world_to_camera();
  for (const Eigen::Vector3d& world : {Eigen::Vector3d(0.7, 0.1, 0.9), Eigen::Vector3d(-0.4, 0.8, 0.2), Eigen::Vector3d(0.2, 0.3, 1.5)}) {
    const Eigen::Vector3d c = (v * world.homogeneous()).head<3>();
    const Eigen::Vector3d opencv(c.x(), -c.y(), -c.z());  // y down, z forward
    const Eigen::Vector2d via_k = (k * opencv).hnormalized();
    const Eigen::Vector2d via_p = camera.project(world);
    EXPECT_NEAR(via_k.x(), via_p.x(), 1e-8);
    EXPECT_NEAR(via_k.y(), via_p.y(), 1e-8);
  }
}

TEST(Camera, DegenerateUpDoesNotProduceNaN) {
  // Looking straight down along up: up x z_c = 0, and the clamped normalisation keeps the matrix finite.
  Camera camera;
  camera.eye = {0, 0, 2};
  camera.look_at = {0, 0, 0};
  camera.up = {0, 0, 1};
  EXPECT_TRUE(camera.world_to_camera().allFinite());
}

}  // namespace
}  // namespace genzi::geometry
