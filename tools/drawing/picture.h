#ifndef BELLMAN_TOOLS_DRAWING_PICTURE_H_
#define BELLMAN_TOOLS_DRAWING_PICTURE_H_

// Every picture the tools draw, in one include: grid pictures of models and
// their values and policies, line charts, their colours, and the files they
// go to.
#include "bellman/tools/drawing/colors.h"
#include "bellman/tools/drawing/grid_picture.h"
#include "bellman/tools/drawing/line_chart.h"
#include "bellman/tools/drawing/picture_format.h"

#endif  // BELLMAN_TOOLS_DRAWING_PICTURE_H_
