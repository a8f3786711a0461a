// RGBA8 images (rows top to bottom) and their PNG (libpng) and JPEG (libjpeg) encodings.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace jetsim::render {

/// An 8-bit RGBA image, rows stored top to bottom, 4 bytes per pixel, no padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;

  void resize(int w, int h) {
    width = w;
    height = h;
    rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4u);
  }
  std::uint8_t* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4u; }
  const std::uint8_t* pixel(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4u; }
};

/// PNG (RGBA, 8 bit). `level` is the zlib compression level 0–9 (3: fast, ~12 ms at 640×480).
std::vector<std::uint8_t> encodePng(const Image& image, int level = 3);
/// Baseline JPEG of the RGB channels (alpha dropped), quality 1–100.
std::vector<std::uint8_t> encodeJpeg(const Image& image, int quality = 85);
/// Writes bytes to a file; throws InputError when it cannot be written.
void writeFile(const std::string& path, const std::vector<std::uint8_t>& bytes);

}  // namespace jetsim::render
