// The OSMesa backend of RenderContext: Mesa renders into a plain memory buffer we own.
#include <GL/osmesa.h>

#include <cstring>

#include "spot/render/render_context.hpp"

namespace spot::render {
namespace {

class OsMesaContext final : public RenderContext {
 public:
  OsMesaContext() = default;
  ~OsMesaContext() override {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  bool create(int width, int height, std::string* error) override {
    if (width <= 0 || height <= 0) {
      if (error) *error = "surface size must be positive";
      return false;
    }
    if (!ctx_) {
      // RGBA colour, 24-bit depth, no stencil or accumulation; compatibility profile (legacy GL).
      ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
      if (!ctx_) {
        if (error) *error = "OSMesaCreateContextExt failed";
        return false;
      }
    }
    buffer_.assign(static_cast<std::size_t>(width) * height * 4, 0);
    width_ = width;
    height_ = height;
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width, height)) {
      if (error) *error = "OSMesaMakeCurrent failed for " + std::to_string(width) + "x" +
                          std::to_string(height) + " (above the backend's limit?)";
      width_ = height_ = 0;
      return false;
    }
    // Row 0 of our buffer is the bottom row, as glReadPixels would give it.
    OSMesaPixelStore(OSMESA_Y_UP, 1);
    return true;
  }

  bool make_current() override {
    if (!ctx_ || width_ == 0) return false;
    return OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_) != 0;
  }

  bool read_pixels(Image* out) override {
    if (!ctx_ || width_ == 0) return false;
    glFinish();
    out->width = width_;
    out->height = height_;
    out->rgba.resize(buffer_.size());
    const std::size_t row = static_cast<std::size_t>(width_) * 4;
    for (int y = 0; y < height_; ++y)
      std::memcpy(out->rgba.data() + static_cast<std::size_t>(y) * row,
                  buffer_.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row);
    return true;
  }

  int width() const override { return width_; }
  int height() const override { return height_; }
  const char* backend() const override { return "osmesa"; }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace

std::unique_ptr<RenderContext> MakeOsMesaContext() { return std::make_unique<OsMesaContext>(); }

}  // namespace spot::render
