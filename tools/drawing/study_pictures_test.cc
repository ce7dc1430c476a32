#include "bellman/tools/drawing/study_pictures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <pugixml.hpp>
#include <vector>

#include "bellman/tests/svg_points.h"

namespace bellman {
namespace {

using ::bellman::testing::SvgPoints;

// The learning curve is the gap J* - J on a log axis, one point per recorded
// exact J (NaN: not recorded, no point); a J at the optimum or above it by
// round-off has a gap <= 0, drawn as a triangle on the bottom edge.
TEST(LearningCurvePicture, PlotsTheGapToTheOptimum) {
  constexpr double kOptimum = 0.8;
  PolicyGradientResult result;
  const std::vector<double> exact = {-10.6, 0.5,      std::nan(""),
                                     0.79,  kOptimum, kOptimum + 1e-15};
  for (size_t i = 0; i < exact.size(); ++i) {
    result.learning_curve.push_back({static_cast<int>(100 * i), 0.0, exact[i]});
  }
  const LearningRun run{"run", &result};
  const CurvePicture picture = LearningCurvePicture("t", {&run, 1}, kOptimum);
  EXPECT_TRUE(picture.log_y);
  ASSERT_EQ(picture.curves.size(), 1u);
  EXPECT_EQ(picture.curves[0].x, (std::vector<double>{0, 100, 300, 400, 500}));
  const std::vector<double>& gap = picture.curves[0].y;
  ASSERT_EQ(gap.size(), 5u);
  EXPECT_DOUBLE_EQ(gap[0], 11.4);
  EXPECT_DOUBLE_EQ(gap[1], kOptimum - 0.5);
  EXPECT_DOUBLE_EQ(gap[2], kOptimum - 0.79);
  EXPECT_EQ(gap[3], 0.0);
  EXPECT_LT(gap[4], 0.0);
  pugi::xml_document document;
  ASSERT_TRUE(
      document.load_string(DrawCurves(picture, PictureFormat::kSvg).c_str()));
  EXPECT_EQ(
      SvgPoints(document.select_node("/svg/polyline[@class='curve']").node())
          .size(),
      3u);
  EXPECT_EQ(
      document.select_nodes("/svg/polygon[@class='at-or-below-zero']").size(),
      2u);
}

}  // namespace
}  // namespace bellman
