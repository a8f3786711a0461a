// FXAA (Lottes' fast approximate anti-aliasing, version 3.11 "quality", search preset 12) as a CPU post-pass
// on an RGBA8 image: pixels whose 4-neighbourhood has a luma contrast above the threshold are re-sampled
// across the edge found by a short search along it; every other pixel is left as it is. The renderer's
// default anti-aliasing (render/README.md, "GL path, anti-aliasing, determinism"; docs/decisions/027).
// Pure arithmetic on the pixels: the same image gives the same result.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "jetsim/render/image.hpp"

namespace jetsim::render {

struct FxaaSettings {
  double edge_threshold = 0.125;       ///< minimum local contrast, relative to the brightest neighbour
  double edge_threshold_min = 0.0312;  ///< minimum local contrast in luma (skips dark noise)
  double subpix = 0.75;                ///< how much single-pixel features (thin lines) are softened, 0–1
};

/// A pixel rectangle [x0, x1) × [y0, y1), rows top to bottom.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Buffers kept between calls (luma, tile masks, the changed pixels).
struct FxaaScratch {
  std::vector<float> luma;
  std::vector<unsigned char> tiles, luma_tiles;
  std::vector<std::pair<std::size_t, std::uint32_t>> changed;
};

/// Anti-aliases `image` in place (alpha untouched). With `regions`, only the 16×16 tiles that meet one of them
/// are filtered (the renderer passes the screen boxes of the solids, their shadows and the plumes); with `mask`
/// (one byte per pixel, rows top to bottom), only pixels whose byte is not 0. Every filtered pixel gets the value
/// that filtering the whole image would give it.
void applyFxaa(Image& image, FxaaScratch& scratch, const FxaaSettings& settings = {},
               const std::vector<PixelRect>* regions = nullptr, const std::vector<std::uint8_t>* mask = nullptr);
void applyFxaa(Image& image, const FxaaSettings& settings = {});

}  // namespace jetsim::render
