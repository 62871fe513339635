#include "genzi/views/select.h"

#include <gtest/gtest.h>

#include "test_errors.h"

#include <cmath>

#include "genzi/core/error.h"
#include "genzi/render/renderer.h"
#include "genzi/scene/import.h"
#include "genzi/scene/ray_index.h"
#include "genzi/views/visibility.h"
#include "procedural_scene.h"
#include "test_paths.h"

namespace genzi::views {
namespace {

using genzi::scene::SceneBuilder;

// What every selection must satisfy: rank order, thresholds, cameras at the right place, and the point visible in
// every kept view (inside the image, and the rendered depth at its pixel is not in front of it).
void expect_valid_selection(const scene::Scene& scene, const scene::RayIndex& index, const ViewSet& set,
                            const ViewOptions& options) {
  ASSERT_GE(set.views.size(), 1u);
  EXPECT_LE(set.views.size(), std::size_t(options.max_views));
  render::Renderer renderer(index, {render::Appearance::of_scene(scene)});
  render::RenderSettings depth_only;
  depth_only.samples_per_pixel = 1;  // pixel centres, as the ranking samples them
  depth_only.no_lighting = true;
  for (std::size_t k = 0; k < set.views.size(); ++k) {
    const View& view = set.views[k];
    EXPECT_EQ(view.id, int(k));
    ASSERT_TRUE(view.visibility_ratio.has_value());
    EXPECT_GT(*view.visibility_ratio, options.min_ratio);
    EXPECT_LE(*view.visibility_ratio, 1.0 + 1e-9);
    if (k > 0) {
      EXPECT_LE(*view.visibility_ratio, *set.views[k - 1].visibility_ratio);
    }
    const geometry::Camera& camera = view.camera;
    EXPECT_TRUE(camera.look_at.isApprox(set.point_world));
    EXPECT_NEAR((camera.eye - set.point_world).norm(), options.distance, 1e-9);
    const double elevation = std::asin((camera.eye - set.point_world).normalized().z()) * 180.0 / M_PI;
    EXPECT_GT(elevation, options.min_elevation_deg);
    EXPECT_LT(elevation, options.max_elevation_deg);

    const Eigen::Vector2d uv = camera.project(set.point_world);
    ASSERT_TRUE(uv.x() >= 0 && uv.x() < camera.width && uv.y() >= 0 && uv.y() < camera.height) << uv.transpose();
    const render::RenderOutput out = renderer.render(camera, depth_only);
    const float rendered = out.depth.at(int(uv.x()), int(uv.y()));
    EXPECT_GT(rendered, 0.f) << "view " << k << ": nothing rendered at the point";
    EXPECT_GE(rendered, camera.depth(set.point_world) - 0.05) << "view " << k << ": the point is occluded";
  }
}

TEST(SelectViews, ProceduralRoomStoolSeat) {
  const scene::Scene room = genzi::test::make_room();
  const scene::RayIndex index(room.mesh);
  const ViewOptions options;
  const ViewSet set = select_views(room, index, genzi::test::room_stool_seat, options);
  expect_valid_selection(room, index, set, options);
  EXPECT_TRUE(set.point_world.isApprox(genzi::test::room_stool_seat));

  // Deterministic: a second run gives the same cameras and ratios, bit for bit.
  const ViewSet again = select_views(room, index, genzi::test::room_stool_seat, options);
  ASSERT_EQ(again.views.size(), set.views.size());
  for (std::size_t k = 0; k < set.views.size(); ++k) {
    EXPECT_EQ(again.views[k].camera.eye, set.views[k].camera.eye);
    EXPECT_EQ(*again.views[k].visibility_ratio, *set.views[k].visibility_ratio);
  }
}

TEST(SelectViews, ShippedHouseArmchair) {
  const auto path = genzi::test::scenes_dir() / "fzk_haus" / "fzk_haus.glb";
  ASSERT_TRUE(std::filesystem::exists(path)) << "shipped scene missing: " << path;
  const scene::Scene house = scene::load_scene(path);
  const scene::RayIndex index(house.mesh);
  const ViewOptions options;
  const Eigen::Vector3d armchair_file(10.84, 0.42, -2.53);
  const ViewSet set = select_views(house, index, armchair_file, options);
  EXPECT_TRUE(set.point_world.isApprox(house.normalization.to_world(armchair_file)));
  expect_valid_selection(house, index, set, options);
  const ViewSet again = select_views(house, index, armchair_file, options);
  ASSERT_EQ(again.views.size(), set.views.size());
  for (std::size_t k = 0; k < set.views.size(); ++k) EXPECT_EQ(again.views[k].camera.eye, set.views[k].camera.eye);

  // The reference rule alone (patch ratio only) keeps a view in which the armrest hides the point itself.
  ViewOptions reference_rule = options;
  reference_rule.require_point_visible = false;
  const ViewSet by_ratio = select_views(house, index, armchair_file, reference_rule);
  int hidden = 0;
  for (const View& v : by_ratio.views) hidden += !sees_point(index, v.camera, by_ratio.point_world);
  EXPECT_GT(hidden, 0);
  EXPECT_EQ(by_ratio.views.size(), std::min<std::size_t>(16, set.views.size() + hidden));
}

TEST(SelectViews, EqualRatiosPutTheLaterCandidateFirst) {
  EXPECT_EQ(rank_order({0.5, 0.9, 0.5, 0.9, 0.1}), (std::vector<int>{3, 1, 2, 0, 4}));
  EXPECT_EQ(rank_order({}), std::vector<int>{});
}

using genzi::test::error_of;

TEST(SelectViews, BadPointsFailWithTheirReason) {
  const scene::Scene room = genzi::test::make_room();
  const scene::RayIndex index(room.mesh);
  const ViewOptions options;
  EXPECT_NE(error_of([&] { select_views(room, index, {10.0, 0.0, 1.0}, options); }).find("outside the scene"), std::string::npos);
  EXPECT_NE(error_of([&] { select_views(room, index, {0.0, 0.0, 1.5}, options); }).find("no surface patch"), std::string::npos);

  // A point at the centre of a closed box is inside solid geometry.
  SceneBuilder solid;
  const int m = solid.material({0.5f, 0.5f, 0.5f});
  solid.room({-3.f, -3.f, 0.f}, {3.f, 3.f, 3.f}, m, m);
  solid.box({-0.3f, -0.3f, 0.f}, {0.3f, 0.3f, 0.6f}, m);
  const scene::Scene with_box = solid.build("box");
  const scene::RayIndex box_index(with_box.mesh);
  EXPECT_NE(error_of([&] { select_views(with_box, box_index, {0.0, 0.0, 0.3}, options); }).find("inside solid"), std::string::npos);
  ViewOptions parity = options;
  parity.sign = scene::SignMethod::parity;
  EXPECT_NE(error_of([&] { select_views(with_box, box_index, {0.0, 0.0, 0.3}, parity); }).find("inside solid"), std::string::npos);
  // With an unsigned SDF (sdf.sign: none) nothing is solid, so the check gives way to the next one (no patch).
  ViewOptions unsigned_sdf = options;
  unsigned_sdf.sign = scene::SignMethod::none;
  EXPECT_NE(error_of([&] { select_views(with_box, box_index, {0.0, 0.0, 0.3}, unsigned_sdf); }).find("no surface patch"),
            std::string::npos);

  // A point on the floor fenced in by four tall separate walls: no camera in the 0..30 degree band sees it.
  SceneBuilder fenced;
  const int f = fenced.material({0.5f, 0.5f, 0.5f});
  fenced.room({-3.f, -3.f, 0.f}, {3.f, 3.f, 3.f}, f, f);
  fenced.box({-0.6f, 0.5f, 0.f}, {0.6f, 0.55f, 1.5f}, f);
  fenced.box({-0.6f, -0.55f, 0.f}, {0.6f, -0.5f, 1.5f}, f);
  fenced.box({0.5f, -0.6f, 0.f}, {0.55f, 0.6f, 1.5f}, f);
  fenced.box({-0.55f, -0.6f, 0.f}, {-0.5f, 0.6f, 1.5f}, f);
  const scene::Scene pen = fenced.build("fenced");
  const scene::RayIndex pen_index(pen.mesh);
  EXPECT_NE(error_of([&] { select_views(pen, pen_index, {0.0, 0.0, 0.0}, options); }).find("too few views"), std::string::npos);

  // On the floor right beside the shelf, the shelf hides the point from about half of the candidates; asking for
  // more views than pass fails.
  const Eigen::Vector3d beside_shelf(-2.45, -0.75, 0.0);
  ViewOptions all_passing = options;
  all_passing.max_views = options.num_candidates;
  const std::size_t passing = select_views(room, index, beside_shelf, all_passing).views.size();
  ASSERT_GT(passing, 0u);
  ASSERT_LT(passing, 40u);  // of 63 candidates
  ViewOptions demanding = all_passing;
  demanding.min_views = int(passing) + 1;
  const std::string too_few = error_of([&] { select_views(room, index, beside_shelf, demanding); });
  EXPECT_NE(too_few.find("too few views"), std::string::npos);
  EXPECT_NE(too_few.find("views.min_views"), std::string::npos);
}

TEST(SelectViews, UserEyesSkipTheRanking) {
  const scene::Scene room = genzi::test::make_room();
  const scene::RayIndex index(room.mesh);
  const ViewOptions options;
  const Eigen::Vector3d p = genzi::test::room_stool_seat;
  const std::vector<Eigen::Vector3d> eyes{p + Eigen::Vector3d(1.5, 0.5, 0.6), p + Eigen::Vector3d(-1.0, 1.0, 1.2)};
  const ViewSet set = views_from_eyes(room, index, p, eyes, options);
  ASSERT_EQ(set.views.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(set.views[k].id, k);
    EXPECT_EQ(set.views[k].camera.eye, eyes[k]);
    ASSERT_TRUE(set.views[k].visibility_ratio.has_value());
    EXPECT_GT(*set.views[k].visibility_ratio, 0.5);
  }
  EXPECT_NE(error_of([&] { views_from_eyes(room, index, p, {p}, options); }).find("eye"), std::string::npos);
}

TEST(ViewOptions, RejectImpossibleConfigs) {
  Config config = Config::defaults();
  EXPECT_NO_THROW(ViewOptions::from_config(config));
  config.set("views.min_views", "17");
  EXPECT_NE(error_of([&] { ViewOptions::from_config(config); }).find("views.min_views"), std::string::npos);
  Config bad_fov = Config::defaults();
  bad_fov.set("views.fov_deg", "180");
  EXPECT_NE(error_of([&] { ViewOptions::from_config(bad_fov); }).find("views.fov_deg"), std::string::npos);
  Config sign = Config::defaults();
  sign.set("sdf.sign", "parity");
  sign.set("sdf.sign_reach", "0.5");
  const ViewOptions read = ViewOptions::from_config(sign);
  EXPECT_EQ(read.sign, scene::SignMethod::parity);
  EXPECT_DOUBLE_EQ(read.sign_reach, 0.5);
  sign.set("sdf.sign_reach", "0");
  EXPECT_NE(error_of([&] { ViewOptions::from_config(sign); }).find("sdf.sign_reach"), std::string::npos);
}

}  // namespace
}  // namespace genzi::views
