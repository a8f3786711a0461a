// The OSMesa renderer: draws a Scene from a Camera into an RGBA image, offscreen and on the CPU (Mesa's
// llvmpipe), with fixed-function lighting (a sun and a fill light), 4× multisample anti-aliasing through a
// multisampled framebuffer object, a fogged ground with grid and the robot's planar shadow, translucent
// plumes, markers drawn through the robot, and the bitmap-font overlay. Rendering is deterministic: the
// same scene, camera and size give the same pixels.
//
// One Renderer owns one OSMesa context. Use it from one thread at a time (each rendering thread owns its
// renderer); render() makes the context current on the calling thread.
#pragma once

#include <memory>
#include <string>

#include "jetsim/render/camera.hpp"
#include "jetsim/render/image.hpp"
#include "jetsim/render/scene.hpp"

namespace jetsim::render {

struct RenderSettings {
  int msaa_samples = 4;  ///< 0 or 1: no anti-aliasing; llvmpipe supports 4
};

class Renderer {
 public:
  explicit Renderer(RenderSettings settings = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders into `out` (resized to width×height; rows top to bottom, alpha 255).
  /// Throws InputError for sizes outside 16…4096.
  void render(const Scene& scene, const Camera& camera, int width, int height, Image& out);
  Image render(const Scene& scene, const Camera& camera, int width, int height);

  /// GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Compatibility…)".
  std::string info() const;
  /// Samples per pixel actually used (1 when multisampling is unavailable).
  int samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks an image size for rendering: 16 ≤ width, height ≤ 4096. Throws InputError naming `where`.
void checkRenderSize(int width, int height, const std::string& where);

}  // namespace jetsim::render
