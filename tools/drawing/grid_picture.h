#ifndef BELLMAN_TOOLS_DRAWING_GRID_PICTURE_H_
#define BELLMAN_TOOLS_DRAWING_GRID_PICTURE_H_

#include <span>
#include <string>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"
#include "bellman/tools/drawing/picture_format.h"

namespace bellman {

// Pictures of grid worlds, drawn as the model's GridLayout says: each cell in
// its kind's fill (on the map alone) or its value's colour, its kind's mark,
// an arrow per action as the layout declares it, and a key of the kinds'
// legends. In SVG every cell is one element (<rect class="cell"
// data-state="s">), each mark carries its kind's name as class (<circle
// class="hole">) and each arrow the class "arrow" (a <polygon>, or a
// <circle> for an action that stays put).

// How values become colours. kSequential: viridis from the smallest value to
// the largest, for quantities whose order matters (values). kSigned: RdBu
// from -m to +m, m = max |x|, so that 0 is the light middle, negative cells
// red and positive blue, for quantities whose sign matters (a reward).
enum class ValueScale { kSequential, kSigned };

// What a grid picture shows. `values` (one per state, or empty for the map
// alone) colours the cells on `scale`, with a colour bar giving the scale;
// `policy` (or null) draws its action's arrow in each non-terminal cell.
// Numbers and arrows drop out by themselves when cells get too small to hold
// them, and grids whose cells would be smaller than kMinVectorCellPixels are
// drawn as a heat map image without marks. The always-visible kind (the
// lake's holes) stays visible at every size: in cells of
// kMinVisibleMarkCellPixels and more it keeps its value's colour and carries
// its mark; in smaller cells (and in the heat map) it is filled with a colour
// the palette does not use (black on viridis, mid grey #808080 on RdBu), and
// the key says so.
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
// Cells coloured by values that are smaller than this (in pixels) fill the
// always-visible kind in one colour, as its mark would be too small to find.
inline constexpr int kMinVisibleMarkCellPixels = 30;

// The picture of `picture` over `mdp`'s grid as the bytes of a PNG or SVG file.
// Throws InvalidInput when the model has no grid, `values` / `policy` do not
// have one entry per state, or a framed state is not a state.
std::string DrawGridPicture(const Mdp& mdp, const GridPicture& picture,
                            PictureFormat format);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_GRID_PICTURE_H_
