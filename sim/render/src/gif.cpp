// Why a fixed palette: a per-clip quantiser (median cut, octree) makes the palette depend on every
// pixel of every frame, so a one-pixel change re-maps the whole clip; a fixed palette keeps frames
// comparable, differencing effective and the output byte-identical between renders.
#include "spot/render/gif.hpp"

#include <gif_lib.h>

#include <algorithm>
#include <cstring>

namespace spot::render {

namespace {

std::array<std::uint8_t, 3> To8(const Rgba& c) {
  auto q = [](float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return {q(c.r), q(c.g), q(c.b)};
}

int Dist2(const std::array<std::uint8_t, 3>& a, int r, int g, int b) {
  const int dr = a[0] - r, dg = a[1] - g, db = a[2] - b;
  return 2 * dr * dr + 4 * dg * dg + db * db;  // rough perceptual weights
}

std::string GifErrorText(int code) {
  const char* s = GifErrorString(code);
  return s ? s : "unknown giflib error";
}

}  // namespace

std::uint8_t GifPalette::index(std::uint8_t r, std::uint8_t g, std::uint8_t b) const {
  const std::uint32_t key = (static_cast<std::uint32_t>(r) << 16) | (static_cast<std::uint32_t>(g) << 8) | b;
  const auto it = std::lower_bound(exact.begin(), exact.end(), std::make_pair(key, std::uint8_t{0}));
  if (it != exact.end() && it->first == key) return it->second;
  return lut[(static_cast<std::size_t>(r >> 3) << 10) | (static_cast<std::size_t>(g >> 3) << 5) | (b >> 3)];
}

GifPalette MakeGifPalette(const std::vector<Rgba>& exact_colors) {
  GifPalette p;
  auto add = [&](std::array<std::uint8_t, 3> c) {
    if (p.colors.size() >= 255) return;
    if (std::find(p.colors.begin(), p.colors.end(), c) == p.colors.end()) p.colors.push_back(c);
  };
  for (const Rgba& c : exact_colors) add(To8(c));
  for (int r = 0; r < 6; ++r)
    for (int g = 0; g < 6; ++g)
      for (int b = 0; b < 6; ++b)
        add({static_cast<std::uint8_t>(51 * r), static_cast<std::uint8_t>(51 * g), static_cast<std::uint8_t>(51 * b)});
  for (int k = 1; p.colors.size() < 255 && k < 64; ++k) {
    const auto v = static_cast<std::uint8_t>((k * 255) / 64);
    add({v, v, v});
  }
  for (std::size_t i = 0; i < p.colors.size(); ++i) {
    const auto& c = p.colors[i];
    p.exact.emplace_back((static_cast<std::uint32_t>(c[0]) << 16) | (static_cast<std::uint32_t>(c[1]) << 8) | c[2],
                         static_cast<std::uint8_t>(i));
  }
  std::sort(p.exact.begin(), p.exact.end());
  p.lut.resize(32 * 32 * 32);
  for (int r = 0; r < 32; ++r)
    for (int g = 0; g < 32; ++g)
      for (int b = 0; b < 32; ++b) {
        const int cr = r * 8 + 4, cg = g * 8 + 4, cb = b * 8 + 4;
        int best = 0, best_d = Dist2(p.colors[0], cr, cg, cb);
        for (std::size_t i = 1; i < p.colors.size(); ++i) {
          const int d = Dist2(p.colors[i], cr, cg, cb);
          if (d < best_d) best_d = d, best = static_cast<int>(i);
        }
        p.lut[(r << 10) | (g << 5) | b] = static_cast<std::uint8_t>(best);
      }
  return p;
}

std::vector<Rgba> ClipPaletteColors(const RenderOptions& o) {
  std::vector<Rgba> out = {
      // Overlay colours first (clip_overlay.cpp uses exactly these).
      {1.0f, 0.0f, 0.0f, 1.0f}, {1.0f, 1.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f, 1.0f},
      {0.20f, 0.40f, 0.80f, 1.0f}, {0.20f, 0.65f, 0.30f, 1.0f}, {0.95f, 0.55f, 0.05f, 1.0f},
      {0.55f, 0.55f, 0.55f, 1.0f}, {0.80f, 0.80f, 0.80f, 1.0f}, {0.60f, 0.20f, 0.70f, 1.0f},
      {0.25f, 0.25f, 0.25f, 1.0f}};
  for (const Rgba& c : {o.background, o.ground, o.grid, o.arena_outline, o.cylinder_sensed, o.cylinder_unsensed,
                        o.vehicle, o.vehicle_nose, o.flown_path, o.cloud_static, o.cloud_dynamic, o.tracked_box,
                        o.path, o.start_marker, o.goal_marker}) {
    out.push_back(c);
    // Shaded tones of lit surfaces (half-Lambert between ambient and full).
    for (double k : {0.45, 0.6, 0.75, 0.9}) {
      out.push_back({static_cast<float>(c.r * k), static_cast<float>(c.g * k), static_cast<float>(c.b * k), 1.0f});
    }
  }
  return out;
}

namespace {

// Every frame valid and of the first frame's size; its size in *w, *h.
bool CheckFrameSizes(const std::vector<Image>& frames, int* w, int* h, std::string* error) {
  if (frames.empty() || !frames[0].valid()) {
    *error = "no frames to write";
    return false;
  }
  *w = frames[0].width, *h = frames[0].height;
  for (const Image& f : frames) {
    if (f.width != *w || f.height != *h || !f.valid()) {
      *error = "frames differ in size";
      return false;
    }
  }
  return true;
}

// The screen descriptor with the 256-entry global palette, then the loop-forever extension.
// nullptr when written, else the name of the block that failed.
const char* PutScreenAndLoop(GifFileType* gif, int w, int h, const GifPalette& palette) {
  std::vector<GifColorType> colors(256, GifColorType{0, 0, 0});
  for (std::size_t i = 0; i < palette.colors.size(); ++i) {
    colors[i] = GifColorType{palette.colors[i][0], palette.colors[i][1], palette.colors[i][2]};
  }
  ColorMapObject* cmap = GifMakeMapObject(256, colors.data());
  EGifSetGifVersion(gif, true);
  const bool screen_ok = EGifPutScreenDesc(gif, w, h, 8, 0, cmap) != GIF_ERROR;
  GifFreeMapObject(cmap);
  if (!screen_ok) return "screen descriptor";
  // Loop forever (NETSCAPE2.0 application extension).
  unsigned char app[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
  unsigned char loop[] = {1, 0, 0};
  if (EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(gif, sizeof app, app) == GIF_ERROR ||
      EGifPutExtensionBlock(gif, sizeof loop, loop) == GIF_ERROR || EGifPutExtensionTrailer(gif) == GIF_ERROR)
    return "loop extension";
  return nullptr;
}

// The frame's pixels as palette indices, row-major, into *out (w * h entries).
void IndexFrame(const Image& f, const GifPalette& palette, std::vector<std::uint8_t>* out) {
  const int n = f.width * f.height;
  for (int i = 0; i < n; ++i) {
    const std::uint8_t* px = f.rgba.data() + 4 * static_cast<std::size_t>(i);
    (*out)[static_cast<std::size_t>(i)] = palette.index(px[0], px[1], px[2]);
  }
}

// An inclusive pixel box.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
};

// The box of pixels where cur differs from prev; one pixel at the origin when none does (an
// identical frame is written as one transparent pixel).
PixelBox ChangedBox(const std::vector<std::uint8_t>& cur, const std::vector<std::uint8_t>& prev, int w, int h) {
  PixelBox b{w, h, -1, -1};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (cur[i] != prev[i]) {
        b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y), b.y1 = std::max(b.y1, y);
      }
    }
  if (b.x1 < 0) b = PixelBox{0, 0, 0, 0};
  return b;
}

// One frame: its delay (graphics control extension), then the pixels of `box`, those equal to
// prev as transparent (prev is null for the first frame, which is written whole and opaque).
// nullptr when written, else the name of the block that failed.
const char* PutFrame(GifFileType* gif, const std::vector<std::uint8_t>& cur, const std::vector<std::uint8_t>* prev,
                     int w, const PixelBox& box, int delay_cs) {
  GraphicsControlBlock gcb;
  gcb.DisposalMode = DISPOSE_DO_NOT;
  gcb.UserInputFlag = false;
  gcb.DelayTime = delay_cs;
  gcb.TransparentColor = prev ? kGifTransparent : NO_TRANSPARENT_COLOR;
  GifByteType ext[4];
  const std::size_t n = EGifGCBToExtension(&gcb, ext);
  if (EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(n), ext) == GIF_ERROR) return "frame delay";
  const int bw = box.x1 - box.x0 + 1, bh = box.y1 - box.y0 + 1;
  if (EGifPutImageDesc(gif, box.x0, box.y0, bw, bh, false, nullptr) == GIF_ERROR) return "image descriptor";
  std::vector<GifPixelType> line(static_cast<std::size_t>(bw));
  for (int y = box.y0; y <= box.y1; ++y) {
    for (int x = box.x0; x <= box.x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      line[static_cast<std::size_t>(x - box.x0)] = (prev && cur[i] == (*prev)[i]) ? kGifTransparent : cur[i];
    }
    if (EGifPutLine(gif, line.data(), bw) == GIF_ERROR) return "image data";
  }
  return nullptr;
}

}  // namespace

bool WriteGif(const std::string& path, const std::vector<Image>& frames, int delay_cs, const GifPalette& palette,
              std::string* error) {
  int w = 0, h = 0;
  if (!CheckFrameSizes(frames, &w, &h, error)) return false;
  int code = 0;
  GifFileType* gif = EGifOpenFileName(path.c_str(), false, &code);
  if (!gif) {
    *error = path + ": " + GifErrorText(code);
    return false;
  }
  auto fail = [&](const std::string& what) {
    int c2 = 0;
    *error = path + ": " + what + ": " + GifErrorText(gif->Error);
    EGifCloseFile(gif, &c2);
    return false;
  };
  if (const char* what = PutScreenAndLoop(gif, w, h, palette)) return fail(what);
  // Each frame after the first holds only the box of pixels that changed since the previous one.
  std::vector<std::uint8_t> prev, cur(static_cast<std::size_t>(w) * h);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    IndexFrame(frames[k], palette, &cur);
    const PixelBox box = k > 0 ? ChangedBox(cur, prev, w, h) : PixelBox{0, 0, w - 1, h - 1};
    if (const char* what = PutFrame(gif, cur, k > 0 ? &prev : nullptr, w, box, delay_cs)) return fail(what);
    prev = cur;
  }
  if (EGifCloseFile(gif, &code) == GIF_ERROR) {
    *error = path + ": " + GifErrorText(code);
    return false;
  }
  return true;
}

bool ReadGif(const std::string& path, std::vector<Image>* frames, std::string* error) {
  frames->clear();
  int code = 0;
  GifFileType* gif = DGifOpenFileName(path.c_str(), &code);
  if (!gif) {
    *error = path + ": " + GifErrorText(code);
    return false;
  }
  if (DGifSlurp(gif) == GIF_ERROR) {
    *error = path + ": " + GifErrorText(gif->Error);
    DGifCloseFile(gif, &code);
    return false;
  }
  const int w = gif->SWidth, h = gif->SHeight;
  bool ok = w > 0 && h > 0 && gif->ImageCount > 0;
  Image canvas = Image::Filled(std::max(w, 1), std::max(h, 1), 0, 0, 0, 0);
  for (int k = 0; ok && k < gif->ImageCount; ++k) {
    const SavedImage& si = gif->SavedImages[k];
    GraphicsControlBlock gcb{};
    gcb.TransparentColor = NO_TRANSPARENT_COLOR;
    gcb.DisposalMode = DISPOSAL_UNSPECIFIED;
    DGifSavedExtensionToGCB(gif, k, &gcb);
    const ColorMapObject* cm = si.ImageDesc.ColorMap ? si.ImageDesc.ColorMap : gif->SColorMap;
    const GifImageDesc& d = si.ImageDesc;
    if (!cm || d.Left < 0 || d.Top < 0 || d.Left + d.Width > w || d.Top + d.Height > h || d.Interlace) {
      ok = false;
      *error = path + ": frame " + std::to_string(k) + " is outside the screen, interlaced or has no colour map";
      break;
    }
    for (int y = 0; y < d.Height; ++y)
      for (int x = 0; x < d.Width; ++x) {
        const int idx = si.RasterBits[static_cast<std::size_t>(y) * d.Width + x];
        if (idx == gcb.TransparentColor || idx >= cm->ColorCount) continue;
        std::uint8_t* px = canvas.at(d.Left + x, d.Top + y);
        px[0] = cm->Colors[idx].Red, px[1] = cm->Colors[idx].Green, px[2] = cm->Colors[idx].Blue, px[3] = 255;
      }
    frames->push_back(canvas);
    if (gcb.DisposalMode == DISPOSE_BACKGROUND) {
      for (int y = 0; y < d.Height; ++y)
        for (int x = 0; x < d.Width; ++x) std::memset(canvas.at(d.Left + x, d.Top + y), 0, 4);
    }
  }
  DGifCloseFile(gif, &code);
  if (!ok && error->empty()) *error = path + ": empty GIF";
  return ok;
}

}  // namespace spot::render
