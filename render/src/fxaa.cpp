// FXAA 3.11 (quality, preset 12) on the CPU, following the structure of Lottes' FxaaPixelShader: local contrast
// test, edge orientation from the 3×3 neighbourhood, a search along the edge for its ends, and a sub-pixel blend.
// Coordinates are in pixels with pixel centres at +0.5; samples outside the image are clamped to the border.
#include "jetsim/render/fxaa.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

namespace jetsim::render {

namespace {

constexpr int kTile = 16;
constexpr int kLumaMargin = 2;
constexpr int kSteps = 5;
constexpr float kStep[kSteps] = {1.0f, 1.5f, 2.0f, 4.0f, 12.0f};  // FXAA_QUALITY__PRESET 12

struct Luma {
  const float* l;
  int w, h;
  float at(int x, int y) const {
    x = std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    return l[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
  }
  /// Bilinear luma at (px, py), pixel centres at +0.5.
  float sample(float px, float py) const {
    const float fx = px - 0.5f, fy = py - 0.5f;
    const float x0 = std::floor(fx), y0 = std::floor(fy);
    const float ax = fx - x0, ay = fy - y0;
    const int ix = static_cast<int>(x0), iy = static_cast<int>(y0);
    const float top = at(ix, iy) + ax * (at(ix + 1, iy) - at(ix, iy));
    const float bottom = at(ix, iy + 1) + ax * (at(ix + 1, iy + 1) - at(ix, iy + 1));
    return top + ay * (bottom - top);
  }
};

/// Bilinear RGB at (px, py) of the source image, rounded to 8 bits; alpha from the nearest pixel.
std::uint32_t sampleColor(const Image& img, float px, float py) {
  const float fx = px - 0.5f, fy = py - 0.5f;
  const float x0 = std::floor(fx), y0 = std::floor(fy);
  const float ax = fx - x0, ay = fy - y0;
  const int ix0 = std::clamp(static_cast<int>(x0), 0, img.width - 1), ix1 = std::min(ix0 + 1, img.width - 1);
  const int iy0 = std::clamp(static_cast<int>(y0), 0, img.height - 1), iy1 = std::min(iy0 + 1, img.height - 1);
  const std::uint8_t *a = img.pixel(ix0, iy0), *b = img.pixel(ix1, iy0), *c = img.pixel(ix0, iy1),
                     *d = img.pixel(ix1, iy1);
  std::uint8_t out[4];
  for (int k = 0; k < 3; ++k) {
    const float top = a[k] + ax * (static_cast<float>(b[k]) - a[k]);
    const float bottom = c[k] + ax * (static_cast<float>(d[k]) - c[k]);
    out[k] = static_cast<std::uint8_t>(std::lround(std::clamp(top + ay * (bottom - top), 0.0f, 255.0f)));
  }
  out[3] = a[3];
  std::uint32_t v;
  std::memcpy(&v, out, 4);
  return v;
}

}  // namespace

void applyFxaa(Image& image, const FxaaSettings& settings) {
  FxaaScratch scratch;
  applyFxaa(image, scratch, settings);
}

void applyFxaa(Image& image, FxaaScratch& scratch, const FxaaSettings& settings, const std::vector<PixelRect>* regions,
               const std::vector<std::uint8_t>* mask) {
  const int w = image.width, h = image.height;
  if (w < 3 || h < 3) return;
  const int tw = (w + kTile - 1) / kTile, th = (h + kTile - 1) / kTile;
  scratch.tiles.assign(static_cast<std::size_t>(tw * th), regions ? 0 : 1);
  if (regions)
    for (const PixelRect& r : *regions) {
      const int x0 = std::max(0, r.x0), y0 = std::max(0, r.y0), x1 = std::min(w, r.x1), y1 = std::min(h, r.y1);
      if (x0 >= x1 || y0 >= y1) continue;
      for (int ty = y0 / kTile; ty <= (y1 - 1) / kTile; ++ty)
        for (int tx = x0 / kTile; tx <= (x1 - 1) / kTile; ++tx)
          scratch.tiles[static_cast<std::size_t>(ty * tw + tx)] = 1;
    }
  // luma wherever the filter may read: the filtered tiles and kLumaMargin tiles around them (the edge search
  // reaches at most 21.5 px along the edge)
  scratch.luma_tiles.assign(scratch.tiles.size(), 0);
  for (int ty = 0; ty < th; ++ty)
    for (int tx = 0; tx < tw; ++tx)
      if (scratch.tiles[static_cast<std::size_t>(ty * tw + tx)])
        for (int uy = std::max(0, ty - kLumaMargin); uy <= std::min(th - 1, ty + kLumaMargin); ++uy)
          for (int ux = std::max(0, tx - kLumaMargin); ux <= std::min(tw - 1, tx + kLumaMargin); ++ux)
            scratch.luma_tiles[static_cast<std::size_t>(uy * tw + ux)] = 1;
  scratch.luma.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (int ty = 0; ty < th; ++ty)
    for (int tx = 0; tx < tw; ++tx) {
      if (!scratch.luma_tiles[static_cast<std::size_t>(ty * tw + tx)]) continue;
      for (int y = ty * kTile; y < std::min(h, (ty + 1) * kTile); ++y) {
        const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
        for (int x = tx * kTile; x < std::min(w, (tx + 1) * kTile); ++x) {
          const std::uint8_t* px = image.rgba.data() + 4u * (row + static_cast<std::size_t>(x));
          // Rec. 601 luma of the (gamma-encoded) colour, 0–1
          scratch.luma[row + static_cast<std::size_t>(x)] =
              (0.299f / 255.0f) * px[0] + (0.587f / 255.0f) * px[1] + (0.114f / 255.0f) * px[2];
        }
      }
    }
  const Luma L{scratch.luma.data(), w, h};
  const float threshold = static_cast<float>(settings.edge_threshold);
  const float threshold_min = static_cast<float>(settings.edge_threshold_min);
  const float subpix = static_cast<float>(settings.subpix);

  // new colours are gathered first so that every sample reads the unfiltered image
  auto& changed = scratch.changed;
  changed.clear();
  const std::uint8_t* only =
      mask && mask->size() == static_cast<std::size_t>(w) * static_cast<std::size_t>(h) ? mask->data() : nullptr;
  auto filterPixel = [&](int x, int y) {
    if (only && !only[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]) return;
    float lumaM = L.at(x, y), lumaN = L.at(x, y - 1), lumaS = L.at(x, y + 1);
    float lumaW = L.at(x - 1, y), lumaE = L.at(x + 1, y);
    const float rangeMax = std::max({lumaM, lumaN, lumaS, lumaW, lumaE});
    const float rangeMin = std::min({lumaM, lumaN, lumaS, lumaW, lumaE});
    const float range = rangeMax - rangeMin;
    if (range < std::max(threshold_min, rangeMax * threshold)) return;

    const float lumaNW = L.at(x - 1, y - 1), lumaNE = L.at(x + 1, y - 1);
    const float lumaSW = L.at(x - 1, y + 1), lumaSE = L.at(x + 1, y + 1);
    const float lumaNS = lumaN + lumaS, lumaWE = lumaW + lumaE;
    const float edgeHorz1 = -2.0f * lumaM + lumaNS, edgeVert1 = -2.0f * lumaM + lumaWE;
    const float lumaNESE = lumaNE + lumaSE, lumaNWNE = lumaNW + lumaNE;
    const float edgeHorz2 = -2.0f * lumaE + lumaNESE, edgeVert2 = -2.0f * lumaN + lumaNWNE;
    const float lumaNWSW = lumaNW + lumaSW, lumaSWSE = lumaSW + lumaSE;
    const float edgeHorz3 = -2.0f * lumaW + lumaNWSW, edgeVert3 = -2.0f * lumaS + lumaSWSE;
    const float edgeHorz = std::abs(edgeHorz3) + 2.0f * std::abs(edgeHorz1) + std::abs(edgeHorz2);
    const float edgeVert = std::abs(edgeVert3) + 2.0f * std::abs(edgeVert1) + std::abs(edgeVert2);
    const bool horzSpan = edgeHorz >= edgeVert;  // the edge runs along x: blend across it in y

    const float subpixA = 2.0f * (lumaNS + lumaWE) + lumaNWSW + lumaNESE;
    if (!horzSpan) {
      lumaN = lumaW;
      lumaS = lumaE;
    }
    const float subpixB = subpixA * (1.0f / 12.0f) - lumaM;
    const float gradientN = lumaN - lumaM, gradientS = lumaS - lumaM;
    float lumaNN = lumaN + lumaM;
    const float lumaSS = lumaS + lumaM;
    const bool pairN = std::abs(gradientN) >= std::abs(gradientS);
    const float gradient = std::max(std::abs(gradientN), std::abs(gradientS));
    const float lengthSign = pairN ? -1.0f : 1.0f;
    const float subpixC = std::clamp(std::abs(subpixB) / range, 0.0f, 1.0f);

    // search along the edge, half a pixel towards the neighbour across it
    float bx = x + 0.5f, by = y + 0.5f;
    if (horzSpan)
      by += 0.5f * lengthSign;
    else
      bx += 0.5f * lengthSign;
    const float ox = horzSpan ? 1.0f : 0.0f, oy = horzSpan ? 0.0f : 1.0f;
    float nx = bx - ox * kStep[0], ny = by - oy * kStep[0];
    float qx = bx + ox * kStep[0], qy = by + oy * kStep[0];
    if (!pairN) lumaNN = lumaSS;
    const float gradientScaled = 0.25f * gradient;
    const bool lumaMLTZero = lumaM - 0.5f * lumaNN < 0.0f;
    float lumaEndN = L.sample(nx, ny) - 0.5f * lumaNN;
    float lumaEndP = L.sample(qx, qy) - 0.5f * lumaNN;
    bool doneN = std::abs(lumaEndN) >= gradientScaled, doneP = std::abs(lumaEndP) >= gradientScaled;
    for (int s = 1; s < kSteps && !(doneN && doneP); ++s) {
      if (!doneN) {
        nx -= ox * kStep[s];
        ny -= oy * kStep[s];
        lumaEndN = L.sample(nx, ny) - 0.5f * lumaNN;
        doneN = std::abs(lumaEndN) >= gradientScaled;
      }
      if (!doneP) {
        qx += ox * kStep[s];
        qy += oy * kStep[s];
        lumaEndP = L.sample(qx, qy) - 0.5f * lumaNN;
        doneP = std::abs(lumaEndP) >= gradientScaled;
      }
    }
    const float dstN = horzSpan ? bx - nx : by - ny, dstP = horzSpan ? qx - bx : qy - by;
    const bool goodSpanN = (lumaEndN < 0.0f) != lumaMLTZero, goodSpanP = (lumaEndP < 0.0f) != lumaMLTZero;
    const bool directionN = dstN < dstP;
    const float dst = std::min(dstN, dstP);
    const bool goodSpan = directionN ? goodSpanN : goodSpanP;
    const float pixelOffset = 0.5f - dst / (dstN + dstP);
    const float subpixD = -2.0f * subpixC + 3.0f, subpixE = subpixC * subpixC;
    const float subpixF = subpixD * subpixE;
    const float subpixH = subpixF * subpixF * subpix;
    const float offset = std::max(goodSpan ? pixelOffset : 0.0f, subpixH);
    if (offset <= 0.0f) return;
    float sx = x + 0.5f, sy = y + 0.5f;
    if (horzSpan)
      sy += offset * lengthSign;
    else
      sx += offset * lengthSign;
    changed.push_back({static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x),
                       sampleColor(image, sx, sy)});
  };
  for (int ty = 0; ty < th; ++ty)
    for (int tx = 0; tx < tw; ++tx) {
      if (!scratch.tiles[static_cast<std::size_t>(ty * tw + tx)]) continue;
      for (int y = ty * kTile; y < std::min(h, (ty + 1) * kTile); ++y)
        for (int x = tx * kTile; x < std::min(w, (tx + 1) * kTile); ++x) filterPixel(x, y);
    }
  for (const auto& [i, v] : changed) std::memcpy(image.rgba.data() + 4u * i, &v, 4);
}

}  // namespace jetsim::render
