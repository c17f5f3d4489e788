// An 8-bit RGBA image in memory, its box-filter downsampling, and PNG files through libpng.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace spot::render {

// Row-major RGBA8 pixels, top row first (as an image viewer shows them).
struct Image {
  int width = 0;
  int height = 0;
  // width * height * 4 bytes.
  std::vector<std::uint8_t> rgba;

  // An image of the given size filled with one colour.
  static Image Filled(int width, int height, std::uint8_t r, std::uint8_t g, std::uint8_t b,
                      std::uint8_t a = 255);
  // True when the size is positive and the buffer matches it.
  bool valid() const {
    return width > 0 && height > 0 && rgba.size() == static_cast<std::size_t>(width) * height * 4;
  }
  // Pointer to pixel (x, y), x to the right, y down (precondition: inside).
  std::uint8_t* at(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  const std::uint8_t* at(int x, int y) const {
    return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4;
  }
};

// Average each factor x factor block into one pixel (factor >= 1; the size must be divisible).
// Returns an invalid (empty) image when it is not.
Image BoxDownsample(const Image& src, int factor);

// Write an RGBA8 PNG. False with *error on failure (bad path, invalid image).
bool WritePng(const std::string& path, const Image& image, std::string* error);
// Read any PNG libpng understands, converted to RGBA8. False with *error on failure.
bool ReadPng(const std::string& path, Image* out, std::string* error);

}  // namespace spot::render
