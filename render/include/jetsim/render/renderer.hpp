// The OSMesa renderer: draws a Scene from a Camera into an RGBA image, offscreen and on the CPU (Mesa's
// llvmpipe), with fixed-function lighting (a sun, a fill light and a ground bounce), anti-aliasing (FXAA on
// the CPU by default, or 4× multisampling through a multisampled framebuffer object), a fogged ground with
// grid and the robot's planar shadow, translucent plumes, markers drawn through the robot, and the
// bitmap-font overlay. Rendering is deterministic: the same scene, camera, size and settings give the same
// pixels.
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

enum class Antialias {
  None,  ///< aliased edges (the cheapest frame)
  Msaa,  ///< multisampled framebuffer with `msaa_samples` samples, resolved by a blit (the renderer before 027)
  Fxaa   ///< FXAA post-pass on the CPU (jetsim/render/fxaa.hpp): about half the cost of 4× MSAA on llvmpipe
};

struct RenderSettings {
  Antialias antialias = Antialias::Fxaa;  ///< docs/decisions/027-faster-frames.md
  int msaa_samples = 4;                   ///< with Antialias::Msaa (llvmpipe supports 4); below 2: none
  /// true: the opaque solids go to the GL as a few world-space vertex arrays (one per kind of draw), with a
  /// tessellation that follows each shape's size on screen; false: one draw call per shape at a fixed fine
  /// tessellation (the renderer before 027).
  bool batched = true;

  /// The drawing path before docs/decisions/027 (4× MSAA, one draw call per shape; today's lighting and shadow),
  /// kept for side-by-side measurements (tests/bench/bench_render.cpp).
  static RenderSettings legacy() { return RenderSettings{Antialias::Msaa, 4, false}; }
  static RenderSettings noAntialias() { return RenderSettings{Antialias::None, 4, true}; }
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
  /// Samples per pixel actually used (1 without multisampling, also when it is unavailable).
  int samples() const;
  const RenderSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Checks an image size for rendering: 16 ≤ width, height ≤ 4096. Throws InputError naming `where`.
void checkRenderSize(int width, int height, const std::string& where);

}  // namespace jetsim::render
