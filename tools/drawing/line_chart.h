#ifndef BELLMAN_TOOLS_DRAWING_LINE_CHART_H_
#define BELLMAN_TOOLS_DRAWING_LINE_CHART_H_

#include <string>
#include <vector>

#include "bellman/tools/drawing/picture_format.h"

namespace bellman {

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

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_LINE_CHART_H_
