#ifndef BELLMAN_TOOLS_DRAWING_COLORS_H_
#define BELLMAN_TOOLS_DRAWING_COLORS_H_

#include "bellman/mdp/grid_layout.h"

namespace bellman {

// Viridis (perceptually uniform, readable with the common colour-vision
// deficiencies and in grey): t = 0 dark purple, t = 1 yellow, t clamped to
// [0, 1]. Its lightness rises with t, so brighter always means larger.
Rgb ViridisColor(double t);

// ColorBrewer's RdBu (diverging, colour-blind-safe, light in the middle):
// t = 0 dark red, 0.5 near white (#f7f7f7), 1 dark blue, t clamped to [0, 1].
// Its lightness falls from the middle towards both ends.
Rgb DivergingColor(double t);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_COLORS_H_
