// GIF writer/reader round trip: palette colours survive exactly, frame differencing composites
// back to the written frames, and the overlay marks land where they are asked to.
#include <gtest/gtest.h>

#include <gif_lib.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include "spot/render/clip_overlay.hpp"
#include "spot/render/gif.hpp"

namespace spot::render {
namespace {

std::string Tmp(const std::string& n) { return ::testing::TempDir() + "/gif_" + std::to_string(::getpid()) + n; }

std::string Slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Gif, PaletteColoursRoundTripExactlyThroughDifferencedFrames) {
  const GifPalette pal = MakeGifPalette(ClipPaletteColors(RenderOptions{}));
  ASSERT_LE(pal.colors.size(), 255u);
  std::vector<Image> frames;
  for (int k = 0; k < 4; ++k) {
    Image f = Image::Filled(40, 30, 222, 232, 245);  // RenderOptions' background
    for (int x = 0; x < 10; ++x) {
      const auto& c = pal.colors[static_cast<std::size_t>(7 * k + x) % pal.colors.size()];
      std::uint8_t* p = f.at(5 + x + 3 * k, 10);
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
    frames.push_back(f);
  }
  frames.push_back(frames.back());  // an unchanged frame
  std::string err;
  ASSERT_TRUE(WriteGif(Tmp("a.gif"), frames, 10, pal, &err)) << err;
  std::vector<Image> back;
  ASSERT_TRUE(ReadGif(Tmp("a.gif"), &back, &err)) << err;
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x)
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(back[k].at(x, y)[c], frames[k].at(x, y)[c]) << "frame " << k << " at " << x << "," << y;
  }
  ASSERT_TRUE(WriteGif(Tmp("b.gif"), frames, 10, pal, &err)) << err;
  EXPECT_EQ(Slurp(Tmp("a.gif")), Slurp(Tmp("b.gif")));
}

// Each frame after the first stores exactly the bounding box of the pixels that differ from the
// previous frame (the oracle: a direct scan of the RGB frames), an unchanged frame one pixel at
// the origin; the first frame is the whole screen without transparency.
TEST(Gif, EachLaterFrameStoresExactlyTheBoxOfChangedPixels) {
  const GifPalette pal = MakeGifPalette(ClipPaletteColors(RenderOptions{}));
  std::vector<Image> frames;
  frames.push_back(Image::Filled(40, 30, 222, 232, 245));
  const int rects[][4] = {{3, 4, 9, 6}, {20, 2, 20, 28}, {0, 29, 39, 29}};  // x0, y0, x1, y1
  for (const auto& r : rects) {
    Image f = frames.back();
    const auto& c = pal.colors[frames.size() * 11 % pal.colors.size()];
    for (int y = r[1]; y <= r[3]; ++y)
      for (int x = r[0]; x <= r[2]; ++x) {
        std::uint8_t* p = f.at(x, y);
        p[0] = c[0], p[1] = c[1], p[2] = c[2];
      }
    frames.push_back(f);
  }
  frames.push_back(frames.back());  // an unchanged frame
  std::string err;
  ASSERT_TRUE(WriteGif(Tmp("box.gif"), frames, 7, pal, &err)) << err;
  int code = 0;
  GifFileType* gif = DGifOpenFileName(Tmp("box.gif").c_str(), &code);
  ASSERT_NE(gif, nullptr);
  ASSERT_NE(DGifSlurp(gif), GIF_ERROR);
  ASSERT_EQ(gif->ImageCount, static_cast<int>(frames.size()));
  for (int k = 0; k < gif->ImageCount; ++k) {
    int x0 = 0, y0 = 0, x1 = 39, y1 = 29;
    if (k > 0) {
      x0 = 40, y0 = 30, x1 = -1, y1 = -1;
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x)
          if (std::memcmp(frames[k].at(x, y), frames[k - 1].at(x, y), 3) != 0)
            x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
      if (x1 < 0) x0 = y0 = x1 = y1 = 0;
    }
    const GifImageDesc& d = gif->SavedImages[k].ImageDesc;
    EXPECT_EQ(d.Left, x0) << "frame " << k;
    EXPECT_EQ(d.Top, y0) << "frame " << k;
    EXPECT_EQ(d.Width, x1 - x0 + 1) << "frame " << k;
    EXPECT_EQ(d.Height, y1 - y0 + 1) << "frame " << k;
    GraphicsControlBlock gcb{};
    ASSERT_EQ(DGifSavedExtensionToGCB(gif, k, &gcb), GIF_OK);
    EXPECT_EQ(gcb.DelayTime, 7);
    EXPECT_EQ(gcb.TransparentColor, k > 0 ? kGifTransparent : NO_TRANSPARENT_COLOR) << "frame " << k;
  }
  DGifCloseFile(gif, &code);
}

TEST(Gif, ArbitraryColoursMapToTheNearbyPaletteEntry) {
  const GifPalette pal = MakeGifPalette({});
  for (int r = 0; r < 256; r += 17)
    for (int g = 0; g < 256; g += 23)
      for (int b = 0; b < 256; b += 29) {
        const auto& c = pal.colors[pal.index(r, g, b)];
        EXPECT_LE(std::abs(c[0] - r) + std::abs(c[1] - g) + std::abs(c[2] - b), 3 * 40) << r << "," << g << "," << b;
      }
}

TEST(ClipOverlay, CollisionMarkerIsRedAtItsCentreAndBarShowsTheModes) {
  Image img = Image::Filled(120, 90, 222, 232, 245);
  DrawCollisionMarker(Vec2(60.5, 40.5), 10, &img);
  EXPECT_EQ(img.at(60, 40)[0], 255);
  EXPECT_EQ(img.at(60, 40)[1], 0);
  EXPECT_EQ(img.at(0, 0)[0], 222);  // untouched far away
  ClipTimeline tl;
  tl.t0_s = 0, tl.t1_s = 10;
  tl.modes = {{0, 5, ClipMode::kInitial}, {5, 10, ClipMode::kBackup}};
  DrawTimeBar(tl, 10.0, &img);
  const int y = 89;
  const Rgba a = ModeColor(ClipMode::kInitial), b = ModeColor(ClipMode::kBackup);
  EXPECT_EQ(img.at(20, y)[2], static_cast<int>(a.b * 255 + 0.5f));
  EXPECT_EQ(img.at(100, y)[0], static_cast<int>(b.r * 255 + 0.5f));
}

}  // namespace
}  // namespace spot::render
