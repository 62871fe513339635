#include "genzi/pose2d/person_box.h"

#include <gtest/gtest.h>

#include "genzi/core/error.h"

namespace genzi::pose2d {
namespace {

TEST(PersonBox, BoundsTheNonzeroPixels) {
  Image8 mask(20, 10, 1, 0);
  mask.at(3, 2) = 255;
  mask.at(15, 7) = 1;
  mask.at(8, 4) = 255;
  const auto box = mask_bounding_box(mask);
  ASSERT_TRUE(box);
  EXPECT_EQ(*box, (std::array<double, 4>{3, 2, 16, 8}));
  EXPECT_EQ(xyxy_to_xywh(*box), (std::array<double, 4>{3, 2, 13, 6}));
}

TEST(PersonBox, OnePixelGivesAOnePixelBoxAndAnyChannelCounts) {
  Image8 mask(5, 5, 3, 0);
  mask.at(4, 0, 2) = 9;
  EXPECT_EQ(person_box_from_mask(mask, "m.png"), (std::array<double, 4>{4, 0, 5, 1}));
}

TEST(PersonBox, EmptyMaskNamesTheFile) {
  const Image8 mask(6, 6, 1, 0);
  EXPECT_FALSE(mask_bounding_box(mask));
  try {
    person_box_from_mask(mask, "views/mask003.png");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, "views/mask003.png");
    EXPECT_EQ(e.context().field, "mask");
  }
}

}  // namespace
}  // namespace genzi::pose2d
