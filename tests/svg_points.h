#ifndef BELLMAN_TESTS_SVG_POINTS_H_
#define BELLMAN_TESTS_SVG_POINTS_H_

#include <pugixml.hpp>
#include <sstream>
#include <utility>
#include <vector>

namespace bellman::testing {

// The "points" attribute of an SVG <polyline> or <polygon>, as (x, y) pairs.
inline std::vector<std::pair<double, double>> SvgPoints(
    const pugi::xml_node& node) {
  std::vector<std::pair<double, double>> points;
  std::istringstream in(node.attribute("points").as_string());
  double x = 0.0;
  double y = 0.0;
  char comma = 0;
  while (in >> x >> comma >> y) points.emplace_back(x, y);
  return points;
}

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_SVG_POINTS_H_
