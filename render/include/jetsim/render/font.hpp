// A 5×7 bitmap font (printable ASCII) drawn straight into an RGBA image, for the frame overlay: no font
// library is needed and the result is the same on every machine.
#pragma once

#include <string>

#include "jetsim/render/image.hpp"

namespace jetsim::render {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;
constexpr int kGlyphAdvance = 6, kLineAdvance = 10;  // in font pixels (before scaling)

/// Width in image pixels of `text` at integer `scale`.
int textWidth(const std::string& text, int scale);
/// Draws `text` with its top-left corner at (x, y), each font pixel a scale×scale block, with a 1-block
/// dark shadow below-right. Characters outside 32–126 draw as '?'. Clips at the image border.
void drawText(Image& image, int x, int y, const std::string& text, const unsigned char rgb[3], int scale);
/// Darkens the rectangle [x, x+w) × [y, y+h) towards black by `amount` (0–1), for text backgrounds.
void darkenRect(Image& image, int x, int y, int w, int h, double amount);

}  // namespace jetsim::render
