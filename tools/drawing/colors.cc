#include "bellman/tools/drawing/colors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>

namespace bellman {
namespace {

// The colour at t in [0, 1] (clamped; NaN as 0) of a map given by evenly
// spaced anchors (0xRRGGBB), interpolated linearly in sRGB.
Rgb InterpolatedColor(std::span<const uint32_t> anchors, double t) {
  const auto rgb = [](uint32_t hex) {
    return Rgb{(hex >> 16 & 0xFF) / 255.0, (hex >> 8 & 0xFF) / 255.0,
               (hex & 0xFF) / 255.0};
  };
  const double position =
      std::clamp(std::isnan(t) ? 0.0 : t, 0.0, 1.0) * (anchors.size() - 1);
  const size_t k = std::min(static_cast<size_t>(position), anchors.size() - 2);
  const double w = position - k;
  const Rgb a = rgb(anchors[k]);
  const Rgb b = rgb(anchors[k + 1]);
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

}  // namespace

Rgb ViridisColor(double t) {
  // Viridis at t = 0, 1/9, ..., 1 (the colours of R's viridis(10), from
  // matplotlib's map): between these anchors the map is close to straight.
  static constexpr std::array<uint32_t, 10> kAnchors = {
      0x440154, 0x482878, 0x3E4A89, 0x31688E, 0x26828E,
      0x1F9E89, 0x35B779, 0x6DCD59, 0xB4DE2C, 0xFDE725};
  return InterpolatedColor(kAnchors, t);
}

Rgb DivergingColor(double t) {
  // ColorBrewer's 11-class RdBu, its middle class #f7f7f7 at t = 0.5.
  static constexpr std::array<uint32_t, 11> kAnchors = {
      0x67001F, 0xB2182B, 0xD6604D, 0xF4A582, 0xFDDBC7, 0xF7F7F7,
      0xD1E5F0, 0x92C5DE, 0x4393C3, 0x2166AC, 0x053061};
  return InterpolatedColor(kAnchors, t);
}

}  // namespace bellman
