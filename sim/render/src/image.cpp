#include "spot/render/image.hpp"

#include <png.h>

#include <cstring>

namespace spot::render {

Image Image::Filled(int width, int height, std::uint8_t r, std::uint8_t g, std::uint8_t b,
                    std::uint8_t a) {
  Image img;
  if (width <= 0 || height <= 0) return img;
  img.width = width;
  img.height = height;
  img.rgba.resize(static_cast<std::size_t>(width) * height * 4);
  for (std::size_t i = 0; i < img.rgba.size(); i += 4) {
    img.rgba[i] = r;
    img.rgba[i + 1] = g;
    img.rgba[i + 2] = b;
    img.rgba[i + 3] = a;
  }
  return img;
}

Image BoxDownsample(const Image& src, int factor) {
  if (!src.valid() || factor < 1 || src.width % factor != 0 || src.height % factor != 0) return {};
  if (factor == 1) return src;
  Image out;
  out.width = src.width / factor;
  out.height = src.height / factor;
  out.rgba.resize(static_cast<std::size_t>(out.width) * out.height * 4);
  const unsigned n = static_cast<unsigned>(factor * factor);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      unsigned sum[4] = {0, 0, 0, 0};
      for (int dy = 0; dy < factor; ++dy) {
        const std::uint8_t* row = src.at(x * factor, y * factor + dy);
        for (int dx = 0; dx < factor; ++dx)
          for (int c = 0; c < 4; ++c) sum[c] += row[dx * 4 + c];
      }
      std::uint8_t* dst = out.at(x, y);
      // Rounded mean: a uniform block keeps its exact colour.
      for (int c = 0; c < 4; ++c) dst[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

// libpng's "simplified" API (1.6+) does its error handling without setjmp in our code.
bool WritePng(const std::string& path, const Image& image, std::string* error) {
  if (!image.valid()) {
    if (error) *error = "invalid image (size " + std::to_string(image.width) + "x" +
                        std::to_string(image.height) + ")";
    return false;
  }
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGBA;
  const int ok = png_image_write_to_file(&png, path.c_str(), 0, image.rgba.data(), 0, nullptr);
  if (!ok) {
    if (error) *error = path + ": cannot write PNG: " + png.message;
    png_image_free(&png);
    return false;
  }
  return true;
}

bool ReadPng(const std::string& path, Image* out, std::string* error) {
  *out = Image();
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str())) {
    if (error) *error = path + ": cannot read PNG: " + png.message;
    return false;
  }
  png.format = PNG_FORMAT_RGBA;
  Image img;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgba.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgba.data(), 0, nullptr)) {
    if (error) *error = path + ": cannot decode PNG: " + png.message;
    png_image_free(&png);
    return false;
  }
  *out = std::move(img);
  return true;
}

}  // namespace spot::render
