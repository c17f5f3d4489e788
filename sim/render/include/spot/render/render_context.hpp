// Where GL draws: a small interface over an offscreen GL context, so that the OSMesa one used now
// can be replaced by an EGL surfaceless context later (newer Mesa drops OSMesa). No window, no X.
#pragma once

#include <memory>
#include <string>

#include "spot/render/image.hpp"

namespace spot::render {

// An offscreen GL (compatibility profile) context with a colour and depth buffer.
// One context per thread; not thread-safe.
class RenderContext {
 public:
  virtual ~RenderContext() = default;
  // (Re)create the drawing surface of width x height pixels and make it current.
  // False with *error when the backend refuses (size above its limit, no GL).
  virtual bool create(int width, int height, std::string* error) = 0;
  // Make this context current on the calling thread. False when not created.
  virtual bool make_current() = 0;
  // Finish drawing and copy the colour buffer into *out (RGBA8, top row first).
  virtual bool read_pixels(Image* out) = 0;
  // Surface size [px] (0 before create()).
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Backend name ("osmesa").
  virtual const char* backend() const = 0;
};

// The OSMesa (Mesa software rasteriser) context.
std::unique_ptr<RenderContext> MakeOsMesaContext();

}  // namespace spot::render
