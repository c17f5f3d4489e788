// Offscreen rendering of a Scene into an Image with legacy fixed-function GL (OSMesa by default),
// in the top (orthographic) or chase (perspective) view, 2x supersampled. The Camera is exposed so
// callers and tests can tell where a world point lands in the picture.
#pragma once

#include <memory>
#include <string>

#include "spot/render/image.hpp"
#include "spot/render/render_context.hpp"
#include "spot/render/scene.hpp"

namespace spot::render {

// View and projection of one frame, and the output image size.
struct Camera {
  // World to eye (OpenGL convention: the camera looks along -z of the eye frame).
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  // Eye to clip.
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();
  // Output size [px].
  int width_px = 0;
  int height_px = 0;
  // Eye position [m].
  Vec3 eye = Vec3::Zero();
  // True for an orthographic projection.
  bool orthographic = false;

  // Output pixel coordinates of a world point (x right, y down, pixel centres at +0.5); false when
  // it is behind the camera or outside the depth range.
  bool project(const Vec3& p_world, Vec2* pixel) const;
};

// The camera for a scene, a view and options (output size from options).
Camera MakeCamera(const Scene& scene, View view, const RenderOptions& options);

// How a render call ended.
enum class RenderStatus {
  kOk,
  kBadOptions,    // size or supersampling out of range
  kContextError,  // the GL context could not be created or read
};
const char* to_string(RenderStatus s);

// Draws scenes. Owns its context (created lazily, resized when the size changes). One per thread.
class Renderer {
 public:
  // With a null context, an OSMesa one is made.
  explicit Renderer(std::unique_ptr<RenderContext> context = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draw `scene` from `view` into *out (options.width_px x options.height_px). On failure *out is
  // left empty and *message says why.
  RenderStatus render(const Scene& scene, View view, const RenderOptions& options, Image* out,
                      std::string* message = nullptr);

 private:
  std::unique_ptr<RenderContext> context_;
};

}  // namespace spot::render
