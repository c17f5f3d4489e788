#include "spot/render/clip_overlay.hpp"

#include <algorithm>
#include <cmath>

namespace spot::render {

namespace {

// The same 8-bit rounding as the GIF palette (gif.cpp), so overlay pixels are exact entries.
void Put(Image* img, int x, int y, const Rgba& c) {
  if (x < 0 || y < 0 || x >= img->width || y >= img->height) return;
  auto q = [](float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  std::uint8_t* p = img->at(x, y);
  p[0] = q(c.r), p[1] = q(c.g), p[2] = q(c.b), p[3] = 255;
}

void FillRect(Image* img, int x0, int y0, int x1, int y1, const Rgba& c) {
  for (int y = std::max(y0, 0); y <= std::min(y1, img->height - 1); ++y)
    for (int x = std::max(x0, 0); x <= std::min(x1, img->width - 1); ++x) Put(img, x, y, c);
}

}  // namespace

ClipMode ParseClipMode(std::string_view n) {
  if (n == "idle") return ClipMode::kIdle;
  if (n == "initial") return ClipMode::kInitial;
  if (n == "incremental") return ClipMode::kIncremental;
  if (n == "backup") return ClipMode::kBackup;
  if (n == "hover") return ClipMode::kHover;
  if (n == "goal_reached") return ClipMode::kGoalReached;
  return ClipMode::kOther;
}

Rgba ModeColor(ClipMode m) {
  switch (m) {
    case ClipMode::kInitial: return {0.20f, 0.40f, 0.80f, 1.0f};
    case ClipMode::kIncremental: return {0.20f, 0.65f, 0.30f, 1.0f};
    case ClipMode::kBackup: return {0.95f, 0.55f, 0.05f, 1.0f};
    case ClipMode::kHover: return {0.25f, 0.25f, 0.25f, 1.0f};
    case ClipMode::kGoalReached: return {0.55f, 0.55f, 0.55f, 1.0f};
    case ClipMode::kOther: return {0.60f, 0.20f, 0.70f, 1.0f};
    case ClipMode::kIdle: break;
  }
  return {1.0f, 1.0f, 1.0f, 1.0f};
}

int TimeBarHeightPx(int h) { return std::max(8, h / 30); }

ClipMode ModeAt(const ClipTimeline& tl, double t) {
  ClipMode m = ClipMode::kIdle;
  for (const ModeSpan& s : tl.modes) {
    if (s.t0_s <= t) m = t < s.t1_s ? s.mode : m;
  }
  return m;
}

void DrawTimeBar(const ClipTimeline& tl, double t_s, Image* img) {
  const int w = img->width, h = img->height, bh = TimeBarHeightPx(h);
  const int top = h - bh;
  const double span = std::max(tl.t1_s - tl.t0_s, 1e-9);
  auto x_of = [&](double t) { return static_cast<int>(std::floor((t - tl.t0_s) / span * w)); };
  for (int x = 0; x < w; ++x) {
    const double t = tl.t0_s + (x + 0.5) / w * span;
    const Rgba c = t <= t_s ? ModeColor(ModeAt(tl, t)) : kOverlayFuture;
    FillRect(img, x, top, x, h - 1, c);
  }
  // Second ticks (taller every 5 s) from the top edge of the bar.
  for (int s = static_cast<int>(std::ceil(tl.t0_s)); s <= tl.t1_s; ++s) {
    const int x = x_of(s);
    FillRect(img, x, top, x, top + (s % 5 == 0 ? bh - 1 : bh / 3), kOverlayBlack);
  }
  FillRect(img, 0, top - 1, w - 1, top - 1, kOverlayBlack);  // separating line
  if (tl.collision_t_s) {
    const int x = std::min(x_of(*tl.collision_t_s), w - 2);
    FillRect(img, x - 1, top - bh / 2, x + 1, h - 1, kCollisionRed);
  }
  const int xc = std::clamp(x_of(t_s), 0, w - 1);
  FillRect(img, xc - 1, top - 2, xc + 1, h - 1, kOverlayBlack);
  // The current mode in the corner.
  const int sq = std::max(10, h / 20);
  FillRect(img, 3, 3, 3 + sq + 1, 3 + sq + 1, kOverlayBlack);
  FillRect(img, 4, 4, 3 + sq, 3 + sq, ModeColor(ModeAt(tl, t_s)));
}

void DrawCollisionMarker(const Vec2& pixel, int radius_px, Image* img) {
  const double cx = pixel.x(), cy = pixel.y();
  const double r = std::max(radius_px, 3);
  const double dot = std::max(2.0, r / 3.0);
  const int x0 = static_cast<int>(std::floor(cx - r - 3)), x1 = static_cast<int>(std::ceil(cx + r + 3));
  const int y0 = static_cast<int>(std::floor(cy - r - 3)), y1 = static_cast<int>(std::ceil(cy + r + 3));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (d <= dot) Put(img, x, y, kCollisionRed);
      else if (std::abs(d - r) <= 1.5) Put(img, x, y, kCollisionRed);
      else if (std::abs(d - r) <= 2.5) Put(img, x, y, kOverlayWhite);
    }
}

}  // namespace spot::render
