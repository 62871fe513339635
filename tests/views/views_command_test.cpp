// `genzi views` end to end, in process: the command as registered by apps/genzi/cmd_views.cpp.
#include <gtest/gtest.h>

#include "test_errors.h"

#include <CLI/CLI.hpp>
#include <filesystem>

#include "commands.h"
#include "test_command.h"
#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "genzi/core/image.h"
#include "genzi/core/npy.h"
#include "genzi/views/views_json.h"
#include "test_paths.h"

namespace genzi::views {
namespace {

namespace fs = std::filesystem;

// Runs `genzi views ARGS...`; genzi::Error propagates as it would to main().
void run(std::vector<std::string> args) { test::run_command(add_views_command, "views", std::move(args)); }

fs::path house() { return genzi::test::scenes_dir() / "fzk_haus" / "fzk_haus.glb"; }

using genzi::test::error_of;

TEST(ViewsCommand, WritesImagesDepthConfigAndViewsJson) {
  ASSERT_TRUE(fs::exists(house())) << "shipped scene missing: " << house();
  const fs::path out = genzi::test::scratch_dir("views_command") / "armchair";
  run({"--scene", house().string(), "--at", "10.84,0.42,-2.53", "--out", out.string(), "--set", "render.image_size=256",
       "--set", "views.max_views=3"});
  const ViewSet set = read_views_json(out / "views.json");
  ASSERT_EQ(set.views.size(), 3u);
  EXPECT_TRUE(set.point_file.isApprox(Eigen::Vector3d(10.84, 0.42, -2.53)));
  for (const View& view : set.views) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "%03d", view.id);
    const Image8 rgb = read_image(out / ("view_" + std::string(stem) + ".png"));
    EXPECT_EQ(rgb.width, 256);
    EXPECT_EQ(rgb.channels, 3);
    const NdArray depth = read_npy(out / ("depth_" + std::string(stem) + ".npy"));
    ASSERT_EQ(depth.shape, (std::vector<std::int64_t>{256, 256}));
    EXPECT_EQ(depth.dtype, DType::f32);
    // The camera looks at the point from 2 m: the centre pixel shows it.
    EXPECT_NEAR(depth.as_double(128 * 256 + 128), 2.0, 0.05);
  }
  EXPECT_FALSE(fs::exists(out / "view_003.png"));
  EXPECT_NE(read_file(out / "config.yaml").find("image_size: 256"), std::string::npos);

  // User-given eyes (world frame) replace the ranking; a second run into the same folder leaves no stale views.
  const fs::path eyes = out.parent_path() / "eyes.json";
  const Eigen::Vector3d p = set.point_world;
  write_file_atomically(eyes, "{\"frame\": \"world\", \"eyes\": [[" + std::to_string(p.x() - 1.5) + ", " +
                                  std::to_string(p.y() + 1.0) + ", " + std::to_string(p.z() + 0.8) + "]]}");
  run({"--scene", house().string(), "--at", "10.84,0.42,-2.53", "--out", out.string(), "--eyes", eyes.string(), "--set",
       "render.image_size=128"});
  EXPECT_EQ(read_views_json(out / "views.json").views.size(), 1u);
  EXPECT_TRUE(fs::exists(out / "view_000.png"));
  EXPECT_FALSE(fs::exists(out / "view_001.png"));
  EXPECT_FALSE(fs::exists(out / "depth_002.npy"));
}

TEST(ViewsCommand, BadInputFailsClearlyAndWritesNothing) {
  ASSERT_TRUE(fs::exists(house())) << "shipped scene missing: " << house();
  const fs::path out = genzi::test::scratch_dir("views_command_bad") / "out";
  for (const std::string at : {"10.84,0.42", "10.84;0.42;-2.53", "a,b,c", "1,2,3,4", "1,nan,2", ""}) {
    const std::string message = error_of([&] { run({"--scene", house().string(), "--at", at, "--out", out.string()}); });
    EXPECT_NE(message.find("--at"), std::string::npos) << "'" << at << "': " << message;
  }
  EXPECT_NE(error_of([&] { run({"--scene", house().string(), "--at", "100,0,0", "--out", out.string()}); }).find("outside the scene"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              run({"--scene", house().string(), "--at", "10.84,0.42,-2.53", "--out", out.string(), "--set", "views.min_views=40"});
            }).find("views.min_views"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace genzi::views
