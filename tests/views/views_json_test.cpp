#include "genzi/views/views_json.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "test_paths.h"

namespace genzi::views {
namespace {

ViewSet example_views() {
  ViewSet set;
  set.file_to_world << 1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1;
  set.point_file = {1.0, 0.5, -2.0};
  set.point_world = {1.0, 2.0, 0.5};
  for (int k = 0; k < 2; ++k) {
    View v;
    v.id = k;
    v.camera.eye = set.point_world + Eigen::Vector3d(2.0 * std::cos(k), 2.0 * std::sin(k), 0.3);
    v.camera.look_at = set.point_world;
    v.visibility_ratio = 0.9 - 0.1 * k;
    set.views.push_back(v);
  }
  set.views[1].visibility_ratio.reset();
  return set;
}

TEST(ViewsJson, RoundTripsAndWritesTheDerivedMatrices) {
  const auto dir = genzi::test::scratch_dir("views_json");
  const ViewSet set = example_views();
  write_views_json(dir / "views.json", set);
  const ViewSet back = read_views_json(dir / "views.json");
  EXPECT_EQ(back.file_to_world, set.file_to_world);
  EXPECT_EQ(back.point_file, set.point_file);
  EXPECT_EQ(back.point_world, set.point_world);
  ASSERT_EQ(back.views.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(back.views[k].camera.eye, set.views[k].camera.eye);
    EXPECT_EQ(back.views[k].camera.width, 512);
    EXPECT_EQ(back.views[k].visibility_ratio, set.views[k].visibility_ratio);
  }
  const auto json = nlohmann::json::parse(read_file(dir / "views.json"));
  EXPECT_EQ(json["views"][0]["intrinsics"][0][0].get<double>(), set.views[0].camera.intrinsics()(0, 0));
  EXPECT_EQ(json["views"][0]["world_to_camera"][2][3].get<double>(), set.views[0].camera.world_to_camera()(2, 3));
  EXPECT_TRUE(json["views"][1]["visibility_ratio"].is_null());
}

TEST(ViewsJson, InconsistentOrMalformedFilesAreRejected) {
  const auto dir = genzi::test::scratch_dir("views_json_bad");
  write_views_json(dir / "views.json", example_views());
  auto json = nlohmann::json::parse(read_file(dir / "views.json"));
  auto write = [&](const nlohmann::json& j) { write_file_atomically(dir / "edited.json", j.dump()); };

  auto edited = json;
  edited["views"][0]["eye"][0] = 5.0;  // the matrix no longer matches
  write(edited);
  EXPECT_THROW(read_views_json(dir / "edited.json"), Error);

  edited = json;
  edited["views"][1].erase("fov_deg");
  write(edited);
  try {
    read_views_json(dir / "edited.json");
    FAIL() << "missing key accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("views[1].fov_deg"), std::string::npos) << e.what();
  }
  write_file_atomically(dir / "broken.json", "{\"views\": [");
  EXPECT_THROW(read_views_json(dir / "broken.json"), Error);
}

TEST(ViewsJson, EyesFilesAreInFileCoordinatesUnlessSaidOtherwise) {
  const auto dir = genzi::test::scratch_dir("eyes_json");
  scene::Normalization n;
  n.file_to_world << 0.01, 0, 0, 0, 0, 0, -0.01, 0, 0, 0.01, 0, 0, 0, 0, 0, 1;  // cm, y up
  write_file_atomically(dir / "file.json", R"({"eyes": [[100, 200, 300]]})");
  write_file_atomically(dir / "world.json", R"({"frame": "world", "eyes": [[1, 2, 3]]})");
  write_file_atomically(dir / "bad.json", R"({"frame": "camera", "eyes": [[1, 2, 3]]})");
  write_file_atomically(dir / "short.json", R"({"eyes": [[1, 2]]})");
  EXPECT_TRUE(read_eyes_json(dir / "file.json", n)[0].isApprox(Eigen::Vector3d(1.0, -3.0, 2.0)));
  EXPECT_EQ(read_eyes_json(dir / "world.json", n)[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(read_eyes_json(dir / "bad.json", n), Error);
  EXPECT_THROW(read_eyes_json(dir / "short.json", n), Error);
}

}  // namespace
}  // namespace genzi::views
