#include "genzi/imagine/inpaint_masks.h"

#include <gtest/gtest.h>
#include <torch/types.h>

#include "test_errors.h"

namespace genzi::imagine {
namespace {

Image8 dot(int size, int x, int y) {
  Image8 mask(size, size, 1);
  mask.at(x, y) = 40;  // an antialiased silhouette edge: any non-zero value counts
  return mask;
}

int count_set(const Image8& mask) {
  int n = 0;
  for (std::uint8_t v : mask.data) n += v == 255;
  return n;
}

TEST(InpaintMasks, DilationGrowsByHalfTheKernelPerIterationAndBinarises) {
  // 3×3 ones kernel twice: the dot becomes a 5×5 square of 255.
  const Image8 grown = dilate_silhouette(dot(20, 10, 10), 3, 2);
  EXPECT_EQ(count_set(grown), 25);
  EXPECT_EQ(grown.at(8, 8), 255);
  EXPECT_EQ(grown.at(12, 12), 255);
  EXPECT_EQ(grown.at(13, 10), 0);
  // No dilation: only the binarisation.
  EXPECT_EQ(count_set(dilate_silhouette(dot(20, 3, 4), 0, 0)), 1);
  // The reference's 11×11, 8 iterations: 5 px per iteration, clipped at the border.
  EXPECT_EQ(count_set(dilate_silhouette(dot(200, 100, 100), 11, 8)), 81 * 81);
  test::expect_error([] { dilate_silhouette(Image8(4, 4, 3), 3, 1); }, {"mask", "1-"});
}

TEST(InpaintMasks, LatentMaskImageIsWhatTheUNetSawUpscaled) {
  // Nearest downsampling by 8 takes pixel (8i, 8j): a mask set only off the sampling grid vanishes.
  at::Tensor mask = torch::zeros({16, 16});
  mask.index_put_({torch::indexing::Slice(1, 8), torch::indexing::Slice(1, 8)}, 1.0);
  mask.index_put_({8, 8}, 1.0);
  const Image8 image = latent_mask_image(mask, 8);
  ASSERT_EQ(image.width, 16);
  ASSERT_EQ(image.channels, 3);
  EXPECT_EQ(image.at(0, 0, 0), 0);
  EXPECT_EQ(image.at(7, 7, 2), 0);
  for (int y = 8; y < 16; ++y)
    for (int x = 8; x < 16; ++x) EXPECT_EQ(image.at(x, y, 1), 255);
}

TEST(InpaintMasks, ImagesRoundTripWithTheReferenceTruncation) {
  Image8 rgba(3, 2, 4);
  for (std::size_t i = 0; i < rgba.data.size(); ++i) rgba.data[i] = std::uint8_t(i * 17);
  const at::Tensor t = rgb_tensor(rgba);
  EXPECT_EQ(t.sizes(), (std::vector<std::int64_t>{1, 3, 2, 3}));
  const Image8 back = rgb_image(t);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(back.at(x, y, c), rgba.at(x, y, c), 1);
  // 0.999 * 255 = 254.7 becomes 254, not 255.
  EXPECT_EQ(rgb_image(torch::full({1, 3, 1, 1}, 0.999)).at(0, 0, 0), 254);
  const Image8 m = mask_image(torch::tensor({{0.2, 0.5}, {0.7, 0.0}}));
  EXPECT_EQ(m.data, (std::vector<std::uint8_t>{0, 255, 255, 0}));
  EXPECT_NEAR(mask_tensor(m)[0][1].item<double>(), 1.0, 1e-7);
}

}  // namespace
}  // namespace genzi::imagine
