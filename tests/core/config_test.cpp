#include "genzi/core/config.h"

#include <gtest/gtest.h>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "test_paths.h"

namespace genzi {

TEST(Config, DefaultsMirrorTheReference) {
  const Config c = Config::defaults();
  EXPECT_EQ(c.integer("seed"), 1);
  EXPECT_EQ(c.integer("views.num_candidates"), 256);
  EXPECT_EQ(c.integer("views.max_views"), 16);
  EXPECT_DOUBLE_EQ(c.number("views.distance"), 2.0);
  EXPECT_DOUBLE_EQ(c.number("views.fov_deg"), 60.0);
  EXPECT_DOUBLE_EQ(c.number("views.patch_radius"), 0.15);
  EXPECT_DOUBLE_EQ(c.number("views.min_ratio"), 0.4);
  EXPECT_TRUE(c.flag("views.use_at_normal"));
  EXPECT_EQ(c.integer("render.image_size"), 512);
  EXPECT_FALSE(c.optional_numbers("render.pt_light_position").has_value());
}

TEST(Config, DottedOverridesParseAsYaml) {
  Config c = Config::defaults();
  c.apply_override("views.max_views=8");
  c.apply_override("render.pt_light_position=[0, 0, 3]");
  c.apply_override("scene.unit=cm");
  EXPECT_EQ(c.integer("views.max_views"), 8);
  EXPECT_EQ(c.optional_numbers("render.pt_light_position")->size(), 3u);
  EXPECT_EQ(c.text("scene.unit"), "cm");
}

TEST(Config, RejectsUnknownKeysAndWrongKinds) {
  Config c = Config::defaults();
  EXPECT_THROW(c.apply_override("views.nonexistent=1"), Error);
  EXPECT_THROW(c.apply_override("views.max_views=[1,2]"), Error);
  EXPECT_THROW(c.apply_override("views.use_at_normal=maybe"), Error);
  EXPECT_THROW(c.apply_override("novalue"), Error);
  EXPECT_THROW(c.apply_override("views..x=1"), Error);
  EXPECT_THROW(c.number("views"), Error);
}

TEST(Config, FileMergeAndRoundTrip) {
  const auto dir = test::scratch_dir("config_roundtrip");
  write_file_atomically(dir / "user.yaml", "views:\n  distance: 3.5\nrender:\n  samples_per_pixel: 1\n");
  Config c = Config::defaults();
  c.merge_file(dir / "user.yaml");
  EXPECT_DOUBLE_EQ(c.number("views.distance"), 3.5);
  c.write(dir / "resolved.yaml");
  Config reread = Config::defaults();
  reread.merge_file(dir / "resolved.yaml");
  EXPECT_DOUBLE_EQ(reread.number("views.distance"), 3.5);
  EXPECT_EQ(reread.integer("render.samples_per_pixel"), 1);
  EXPECT_EQ(reread.to_yaml(), c.to_yaml());
}

TEST(Config, MalformedYamlNamesTheFile) {
  Config c = Config::defaults();
  try {
    c.merge_yaml("views: [unclosed", "bad.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "bad.yaml");
  }
}

}  // namespace genzi
