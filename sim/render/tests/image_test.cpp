// PNG write/read round trip and the box filter against hand-computed means.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "spot/core/rng.hpp"
#include "spot/render/image.hpp"

namespace spot::render {
namespace {

TEST(Image, PngWriteThenReadIsLossless) {
  Image img = Image::Filled(37, 21, 0, 0, 0);
  Rng rng(3);
  for (auto& b : img.rgba) b = static_cast<std::uint8_t>(rng.uniform_int(256));
  const std::string path = ::testing::TempDir() + "/spot_image_test.png";
  std::string err;
  ASSERT_TRUE(WritePng(path, img, &err)) << err;
  Image back;
  ASSERT_TRUE(ReadPng(path, &back, &err)) << err;
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 21);
  EXPECT_EQ(back.rgba, img.rgba);
  std::remove(path.c_str());
}

TEST(Image, BadPathsAndFilesAreReportedNotThrown) {
  std::string err;
  EXPECT_FALSE(WritePng("/nonexistent-dir/x.png", Image::Filled(2, 2, 1, 2, 3), &err));
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(WritePng(::testing::TempDir() + "/empty.png", Image(), &err));
  const std::string path = ::testing::TempDir() + "/spot_not_a_png.png";
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("this is not a PNG", f);
    std::fclose(f);
  }
  Image back;
  err.clear();
  EXPECT_FALSE(ReadPng(path, &back, &err));
  EXPECT_FALSE(err.empty());
  EXPECT_FALSE(back.valid());
  std::remove(path.c_str());
}

TEST(Image, BoxDownsampleAveragesEachBlock) {
  Image img = Image::Filled(4, 2, 0, 0, 0);
  // Block (0,0): values 0, 100, 200, 255 in red -> rounded mean 139 (555 / 4 = 138.75).
  img.at(0, 0)[0] = 0;
  img.at(1, 0)[0] = 100;
  img.at(0, 1)[0] = 200;
  img.at(1, 1)[0] = 255;
  // Block (1,0): uniform green 77 stays exactly 77.
  for (int y = 0; y < 2; ++y)
    for (int x = 2; x < 4; ++x) img.at(x, y)[1] = 77;
  const Image small = BoxDownsample(img, 2);
  ASSERT_EQ(small.width, 2);
  ASSERT_EQ(small.height, 1);
  EXPECT_EQ(small.at(0, 0)[0], 139);
  EXPECT_EQ(small.at(1, 0)[1], 77);
  EXPECT_EQ(small.at(1, 0)[0], 0);
  EXPECT_FALSE(BoxDownsample(Image::Filled(3, 2, 0, 0, 0), 2).valid());  // not divisible
}

}  // namespace
}  // namespace spot::render
