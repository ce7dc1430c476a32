#ifndef BELLMAN_TOOLS_PICTURE_H_
#define BELLMAN_TOOLS_PICTURE_H_

#include <functional>
#include <span>
#include <string>
#include <vector>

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
  // States framed in vermillion, e.g. where a re-planned policy differs from
  // the expert's; `framed_label` (if not empty) explains the frame in the key.
  std::span<const int> framed_states;
  std::string framed_label;
};

// Cells smaller than this (in pixels) are drawn as one raster image.
inline constexpr int kMinVectorCellPixels = 4;

// The picture of `picture` over `mdp`'s grid as the bytes of a PNG or SVG file.
// Throws InvalidInput when the model has no grid, `values` / `policy` do not
// have one entry per state, or a framed state is not a state.
std::string DrawGridPicture(const Mdp& mdp, const GridPicture& picture,
                            PictureFormat format);

// Two policies on one grid: the first's arrows in the contrast colour, the
// second's in vermillion where it differs. A differing cell is framed in
// vermillion when the difference is real (listed in `disagreeing_states`, as
// PolicyAgreement gives them) and in blue when it is a tie (both actions are
// best within the tie tolerance).
struct PolicyComparisonPicture {
  std::string title;
  std::string first_label = "first policy";
  std::string second_label = "second policy";
  const DeterministicPolicy* first = nullptr;
  const DeterministicPolicy* second = nullptr;
  std::span<const int> disagreeing_states;
};
std::string DrawPolicyComparison(const Mdp& mdp,
                                 const PolicyComparisonPicture& picture,
                                 PictureFormat format);

// Curves on shared axes, e.g. the sup-norm change per iteration of several
// planners on a log scale. Points that the axes cannot show (non-finite, or
// <= 0 on a log axis) are left out. Each curve gets a colour of Okabe and
// Ito's colour-blind-safe palette and a line in the legend; in SVG each curve
// is one <polyline class="curve">.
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

#endif  // BELLMAN_TOOLS_PICTURE_H_
