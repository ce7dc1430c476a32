#ifndef BELLMAN_TOOLS_PICTURE_H_
#define BELLMAN_TOOLS_PICTURE_H_

#include <span>
#include <string>

#include "mdp/mdp.h"
#include "mdp/policy.h"

namespace bellman {

// Pictures of grid worlds, as PNG (cairo's image surface) or SVG (written
// directly, so that every cell is one element a script can find: <rect
// class="cell" data-state="s">). Both come from one drawing routine over a
// small canvas interface, so the two formats show the same picture.

enum class PictureFormat { kPng, kSvg };

// The format named by a file's extension (.png or .svg, any case). Throws
// InvalidInput naming the path otherwise.
PictureFormat PictureFormatOfPath(const std::string& path);

// A colour with components in [0, 1].
struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
};

// Viridis (perceptually uniform, readable with the common colour-vision
// deficiencies and in grey): t = 0 dark purple, t = 1 yellow, t clamped to
// [0, 1]. Its lightness rises with t, so brighter always means larger.
Rgb ViridisColor(double t);

// What a grid picture shows. `values` (one per state, or empty for the map
// alone) colours the cells, with a legend giving the scale; `policy` (or null)
// draws an arrow per non-terminal cell for the lake actions 0 left, 1 down,
// 2 right, 3 up; holes, the start and goals are marked. Numbers and arrows drop
// out by themselves when cells get too small to hold them, and grids whose
// cells would be smaller than kMinVectorCellPixels are drawn as a heat map
// image.
struct GridPicture {
  std::string title;
  std::string value_label = "V(s)";
  std::span<const double> values;
  const DeterministicPolicy* policy = nullptr;
  bool numbers = true;  // the value in each cell, where it fits
};

// Cells smaller than this (in pixels) are drawn as one raster image.
inline constexpr int kMinVectorCellPixels = 4;

// The picture of `picture` over `mdp`'s grid as the bytes of a PNG or SVG file.
// Throws InvalidInput when the model has no grid, or `values` / `policy` do not
// have one entry per state.
std::string DrawGridPicture(const Mdp& mdp, const GridPicture& picture,
                            PictureFormat format);

// DrawGridPicture in the format of `path`'s extension, written atomically.
void WriteGridPicture(const std::string& path, const Mdp& mdp,
                      const GridPicture& picture);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_PICTURE_H_
