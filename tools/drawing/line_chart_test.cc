#include "bellman/tools/drawing/line_chart.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <pugixml.hpp>
#include <random>
#include <string>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tests/decoded_png.h"
#include "bellman/tests/svg_points.h"

namespace bellman {
namespace {

using ::bellman::testing::DecodedPng;
using ::bellman::testing::SvgPoints;

// On a log axis each decade takes the same height and larger is higher;
// NaN is left out, and 0 and negative values are triangles on the bottom
// edge, at their x, that the legend explains.
TEST(Curves, LogAxisSpacesDecadesEvenly) {
  CurvePicture picture;
  picture.log_y = true;
  picture.curves.push_back({"halving", {1, 2, 3, 4}, {1.0, 0.1, 0.01, 0.001}});
  picture.curves.push_back(
      {"with gaps", {1, 2, 3, 4}, {0.5, 0.0, -1.0, std::nan("")}});
  pugi::xml_document document;
  ASSERT_TRUE(
      document.load_string(DrawCurves(picture, PictureFormat::kSvg).c_str()));
  const pugi::xpath_node_set curves =
      document.select_nodes("/svg/polyline[@class='curve']");
  ASSERT_EQ(curves.size(), 2u);
  const auto decades = SvgPoints(curves[0].node());
  ASSERT_EQ(decades.size(), 4u);
  for (size_t i = 1; i < decades.size(); ++i) {
    EXPECT_GT(decades[i].first, decades[i - 1].first);
    EXPECT_GT(decades[i].second, decades[i - 1].second);  // lower on screen
    // The SVG writes 6 significant digits: 1e-3 of a pixel at this size,
    // so differences of two coordinates agree within 2e-3.
    EXPECT_NEAR(decades[i].second - decades[i - 1].second,
                decades[1].second - decades[0].second, 2e-3);
  }
  const auto with_gaps = SvgPoints(curves[1].node());
  ASSERT_EQ(with_gaps.size(), 1u);
  const pugi::xpath_node_set below =
      document.select_nodes("/svg/polygon[@class='at-or-below-zero']");
  ASSERT_EQ(below.size(), 2u);
  const pugi::xml_node frame =
      document.select_node("/svg/rect[not(@class)][@fill='none']").node();
  // The frame's stroke is 1 px wide, drawn inside the plot's edge.
  const double bottom = frame.attribute("y").as_double() +
                        frame.attribute("height").as_double() + 0.5;
  // x = 2 and 3, as far right of the point at x = 1 as the decades' points.
  for (size_t k = 0; k < below.size(); ++k) {
    const auto tip = SvgPoints(below[k].node()).back();
    EXPECT_NEAR(tip.first, decades[k + 1].first, 1e-3);
    EXPECT_NEAR(tip.second, bottom, 1e-3);
  }
  EXPECT_NE(document.select_node("/svg/text[.='≤ 0, below the log axis']"),
            pugi::xpath_node());
  // Without such values, no triangle and no legend line for them.
  picture.curves.pop_back();
  pugi::xml_document positive;
  ASSERT_TRUE(
      positive.load_string(DrawCurves(picture, PictureFormat::kSvg).c_str()));
  EXPECT_TRUE(positive.select_nodes("/svg/polygon").empty());
  EXPECT_FALSE(positive.select_node("/svg/text[.='≤ 0, below the log axis']"));
  const DecodedPng png(DrawCurves(picture, PictureFormat::kPng));
  EXPECT_TRUE(png.ok());
}

// The legend goes to the corner where it hides the least of the curves: top
// right over a curve that falls to the right; bottom right when one curve
// runs along the top and another along the bottom on the left.
TEST(Curves, TheLegendAvoidsTheCurves) {
  const auto legend_is_high = [](const CurvePicture& picture) {
    pugi::xml_document document;
    EXPECT_TRUE(
        document.load_string(DrawCurves(picture, PictureFormat::kSvg).c_str()));
    const pugi::xpath_node legend =
        document.select_node("/svg/rect[@class='legend']");
    EXPECT_TRUE(legend);
    const pugi::xpath_node_set curves =
        document.select_nodes("/svg/polyline[@class='curve']");
    double low = 1e300;
    double high = -1e300;
    for (const pugi::xpath_node& curve : curves) {
      for (const auto& [x, y] : SvgPoints(curve.node())) {
        low = std::min(low, y);
        high = std::max(high, y);
      }
    }
    return legend.node().attribute("y").as_double() < (low + high) / 2;
  };
  CurvePicture falls;
  // Short of the axis' ends (0 and 3), where the inset box would not reach.
  falls.curves.push_back({"falls", {0, 1, 2, 3}, {2.9, 2.9, 0.1, 0.1}});
  EXPECT_TRUE(legend_is_high(falls));
  CurvePicture ceiling;
  ceiling.curves.push_back({"ceiling", {0, 3}, {2.9, 2.9}});
  ceiling.curves.push_back({"floor on the left", {0, 1}, {0.1, 0.1}});
  EXPECT_FALSE(legend_is_high(ceiling));
}

// A legend hides no curve drawn as a single dot either: with a floor along
// the bottom and a dot in the top right, it takes the top left.
TEST(Curves, TheLegendAvoidsASinglePoint) {
  CurvePicture picture;
  picture.curves.push_back({"floor", {0, 3}, {0.1, 0.1}});
  picture.curves.push_back({"dot", {2.9}, {2.9}});
  pugi::xml_document document;
  ASSERT_TRUE(
      document.load_string(DrawCurves(picture, PictureFormat::kSvg).c_str()));
  const pugi::xml_node legend =
      document.select_node("/svg/rect[@class='legend']").node();
  const pugi::xml_node frame =
      document.select_node("/svg/rect[not(@class)][@fill='none']").node();
  ASSERT_TRUE(legend && frame);
  const double middle_x = frame.attribute("x").as_double() +
                          frame.attribute("width").as_double() / 2;
  const double middle_y = frame.attribute("y").as_double() +
                          frame.attribute("height").as_double() / 2;
  EXPECT_LT(legend.attribute("x").as_double(), middle_x);
  EXPECT_LT(legend.attribute("y").as_double(), middle_y);
}

// The value axis of a curve, over ranges of every size and place: its labels
// (the end-anchored texts) are evenly spaced by 1, 2 or 5 times a power of
// ten, the first at or below the data and the last at or above it, within a
// step of it, four to eight of them (the step is the first of those at least
// a sixth of the range, so 2.4 to 6 steps span the data, and rounding its ends
// out to whole steps adds less than two).
TEST(Curves, ValueTicksAreRoundAndCoverTheData) {
  Rng rng(1215);
  std::uniform_real_distribution<double> exponent(-4.0, 4.0);
  std::uniform_real_distribution<double> place(-5.0, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double width = std::pow(10.0, exponent(rng));
    const double low = place(rng) * width;
    const double high = low + width;
    SCOPED_TRACE(internal::StrFormat("[%.17g, %.17g]", low, high));
    CurvePicture picture;
    picture.curves.push_back({"c", {0, 1}, {low, high}});
    pugi::xml_document document;
    ASSERT_TRUE(
        document.load_string(DrawCurves(picture, PictureFormat::kSvg).c_str()));
    std::vector<double> ticks;
    for (const pugi::xpath_node& label :
         document.select_nodes("/svg/text[@text-anchor='end']")) {
      ticks.push_back(std::stod(label.node().child_value()));
    }
    ASSERT_GE(ticks.size(), 4u);
    ASSERT_LE(ticks.size(), 8u);
    const double step = ticks[1] - ticks[0];
    // Nudged up, so that a step a rounding short of 10^k counts as 10^k.
    const double mantissa =
        step / std::pow(10.0, std::floor(std::log10(step * (1.0 + 1e-9))));
    EXPECT_TRUE(std::abs(mantissa - 1.0) < 1e-6 ||
                std::abs(mantissa - 2.0) < 1e-6 ||
                std::abs(mantissa - 5.0) < 1e-6)
        << step;
    // Labels carry 6 significant digits.
    const double rounding = 1e-5 * std::max(std::abs(low), std::abs(high));
    for (size_t i = 1; i < ticks.size(); ++i) {
      EXPECT_NEAR(ticks[i] - ticks[i - 1], step, rounding + 1e-9 * step);
    }
    EXPECT_LE(ticks.front(), low + rounding);
    EXPECT_GT(ticks.front(), low - step);
    EXPECT_GE(ticks.back(), high - rounding);
    EXPECT_LT(ticks.back(), high + step);
  }
}

TEST(Curves, MismatchedLengthsAreRefused) {
  CurvePicture picture;
  EXPECT_THROW(DrawCurves(picture, PictureFormat::kPng), InvalidInput);
  picture.curves.push_back({"short", {1, 2, 3}, {1, 2}});
  EXPECT_THROW(DrawCurves(picture, PictureFormat::kPng), InvalidInput);
}

}  // namespace
}  // namespace bellman
