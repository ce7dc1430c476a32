#include "bellman/tools/drawing/colors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "bellman/mdp/base/strings.h"
#include "bellman/tests/decoded_png.h"

namespace bellman {
namespace {

using ::bellman::testing::Luminance;

TEST(ViridisColor, LightnessRisesWithTheValue) {
  double previous = -1.0;
  for (int k = 0; k <= 100; ++k) {
    const double luminance = Luminance(ViridisColor(k / 100.0));
    EXPECT_GT(luminance, previous) << k;
    previous = luminance;
  }
  EXPECT_EQ(Luminance(ViridisColor(-3.0)), Luminance(ViridisColor(0.0)));
  EXPECT_EQ(Luminance(ViridisColor(7.0)), Luminance(ViridisColor(1.0)));
}

// ColorBrewer's published RdBu, 11 classes, as the oracle: its classes sit at
// t = k / 10, the middle one (#f7f7f7) at 0.5.
TEST(DivergingColor, IsColorBrewersRdBuLightestInTheMiddle) {
  const std::vector<std::string> rdbu = {
      "#67001f", "#b2182b", "#d6604d", "#f4a582", "#fddbc7", "#f7f7f7",
      "#d1e5f0", "#92c5de", "#4393c3", "#2166ac", "#053061"};
  for (int k = 0; k <= 10; ++k) {
    const Rgb c = DivergingColor(k / 10.0);
    EXPECT_EQ(internal::StrFormat("#%02x%02x%02x",
                                  static_cast<int>(std::lround(c.r * 255)),
                                  static_cast<int>(std::lround(c.g * 255)),
                                  static_cast<int>(std::lround(c.b * 255))),
              rdbu[k])
        << k;
  }
  // Lightness falls from the middle outwards on both sides; red below the
  // middle, blue above it.
  for (int k = 1; k <= 50; ++k) {
    const double out = k / 100.0;
    const double in = (k - 1) / 100.0;
    EXPECT_LT(Luminance(DivergingColor(0.5 + out)),
              Luminance(DivergingColor(0.5 + in)))
        << k;
    EXPECT_LT(Luminance(DivergingColor(0.5 - out)),
              Luminance(DivergingColor(0.5 - in)))
        << k;
    EXPECT_GT(DivergingColor(0.5 - out).r, DivergingColor(0.5 - out).b);
    EXPECT_GT(DivergingColor(0.5 + out).b, DivergingColor(0.5 + out).r);
  }
}

}  // namespace
}  // namespace bellman
