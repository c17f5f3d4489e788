// Animated GIF files through giflib (libgif-dev): a fixed, deterministic 256-colour palette that
// every renderer colour is mapped into (no per-clip quantiser, so two renders of one clip are
// byte-identical), frame differencing (unchanged pixels become transparent, the changed box only),
// and a reader that composites the frames back (tests, `spotsim report` image checks).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "spot/render/image.hpp"
#include "spot/render/scene.hpp"

namespace spot::render {

// 255 opaque colours plus one transparent index (kGifTransparent) for frame differencing.
struct GifPalette {
  // RGB triples of the opaque entries (index 0..254).
  std::vector<std::array<std::uint8_t, 3>> colors;
  // Nearest palette index for every 5-bit-per-channel RGB cell (32 x 32 x 32), built once.
  std::vector<std::uint8_t> lut;
  // (0xRRGGBB, index) of every entry, sorted: exact colours are found by binary search.
  std::vector<std::pair<std::uint32_t, std::uint8_t>> exact;
  // Palette index of an RGB colour: exact for a colour listed in the palette, else the nearest
  // entry of its 5-bit cell (deterministic).
  std::uint8_t index(std::uint8_t r, std::uint8_t g, std::uint8_t b) const;
};

// Index kept for "unchanged since the previous frame".
constexpr std::uint8_t kGifTransparent = 255;

// The palette: the given colours first (exactly representable: the scene's named colours, their
// shaded tones, the overlay colours), then a 6 x 6 x 6 colour cube and a grey ramp.
GifPalette MakeGifPalette(const std::vector<Rgba>& exact_colors);

// The exact colours a clip should keep: RenderOptions' named colours at full and ambient shade,
// and the overlay colours (clip_overlay.hpp).
std::vector<Rgba> ClipPaletteColors(const RenderOptions& options);

// Write frames (all the same size) as a looping animated GIF, delay_cs hundredths of a second per
// frame. False with *error (empty list, size mismatch, giflib failure).
bool WriteGif(const std::string& path, const std::vector<Image>& frames, int delay_cs,
              const GifPalette& palette, std::string* error);

// Read a GIF and composite its frames (disposal "leave in place" / "background", transparency)
// into full RGBA images. False with *error when giflib cannot decode it.
bool ReadGif(const std::string& path, std::vector<Image>* frames, std::string* error);

}  // namespace spot::render
