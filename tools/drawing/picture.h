#ifndef BELLMAN_TOOLS_DRAWING_PICTURE_H_
#define BELLMAN_TOOLS_DRAWING_PICTURE_H_

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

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

// ColorBrewer's RdBu (diverging, colour-blind-safe, light in the middle):
// t = 0 dark red, 0.5 near white (#f7f7f7), 1 dark blue, t clamped to [0, 1].
// Its lightness falls from the middle towards both ends.
Rgb DivergingColor(double t);

// How values become colours. kSequential: viridis from the smallest value to
// the largest, for quantities whose order matters (values). kSigned: RdBu
// from -m to +m, m = max |x|, so that 0 is the light middle, negative cells
// red and positive blue, for quantities whose sign matters (a reward).
enum class ValueScale { kSequential, kSigned };

// What a grid picture shows. `values` (one per state, or empty for the map
// alone) colours the cells on `scale`, with a colour bar giving the scale;
// `policy` (or null) draws an arrow per non-terminal cell for the lake actions
// 0 left, 1 down, 2 right, 3 up; holes, the start and goals are marked.
// Numbers and arrows drop out by themselves when cells get too small to hold
// them, and grids whose cells would be smaller than kMinVectorCellPixels are
// drawn as a heat map image. Holes stay visible at every size: in cells of
// kMinHoleDotCellPixels and more they keep their value's colour and carry a
// dot; in smaller cells (and in the heat map) they are filled with a colour
// their palette does not use (black on viridis, mid grey #808080 on RdBu),
// and the key says so.
struct GridPicture {
  std::string title;
  std::string value_label = "V(s)";
  std::span<const double> values;
  ValueScale scale = ValueScale::kSequential;
  const DeterministicPolicy* policy = nullptr;
  bool numbers = true;  // the value in each cell, where it fits
  // States framed in vermillion, e.g. where a re-planned policy differs from
  // the expert's; `framed_label` (if not empty) explains the frame in the key.
  std::span<const int> framed_states;
  std::string framed_label;
};

// Cells smaller than this (in pixels) are drawn as one raster image.
inline constexpr int kMinVectorCellPixels = 4;
// Holes in cells smaller than this (in pixels) are filled in one colour.
inline constexpr int kMinHoleDotCellPixels = 30;

// The picture of `picture` over `mdp`'s grid as the bytes of a PNG or SVG file.
// Throws InvalidInput when the model has no grid, `values` / `policy` do not
// have one entry per state, or a framed state is not a state.
std::string DrawGridPicture(const Mdp& mdp, const GridPicture& picture,
                            PictureFormat format);

// Curves on shared axes, e.g. the sup-norm change per iteration of several
// planners on a log scale. Non-finite points, and points <= 0 on a log x
// axis, are left out; a point <= 0 on a log y axis is a triangle on the
// bottom edge at its x (<polygon class="at-or-below-zero"> in SVG), which the
// legend explains. Each curve gets a colour of Okabe and Ito's
// colour-blind-safe palette and a line in the legend; in SVG each curve is
// one <polyline class="curve"> through its other points.
struct Curve {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
};
struct CurvePicture {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  std::vector<Curve> curves;
};
// Throws InvalidInput for no curves or a curve whose x and y differ in length.
std::string DrawCurves(const CurvePicture& picture, PictureFormat format);

class OutputFiles;
// Sets the output `option` of `outputs`, a picture file, to the bytes `draw`
// makes in the format of its path's extension; e.g. SetPicture(outputs,
// "--plot", [&](PictureFormat f) { return DrawGridPicture(mdp, picture, f);
// }). Throws InvalidInput for an unknown extension before drawing anything.
void SetPicture(OutputFiles& outputs, const std::string& option,
                const std::function<std::string(PictureFormat)>& draw);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_PICTURE_H_
