#include "bellman/tools/drawing/picture.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <pugixml.hpp>
#include <random>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/svg_points.h"
#include "bellman/tools/drawing/study_pictures.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::bellman::testing::SvgPoints;

struct ReadState {
  const std::string* bytes;
  size_t offset = 0;
};

cairo_status_t ReadFromString(void* closure, unsigned char* data,
                              unsigned int length) {
  auto* state = static_cast<ReadState*>(closure);
  if (state->offset + length > state->bytes->size()) {
    return CAIRO_STATUS_READ_ERROR;
  }
  std::copy_n(state->bytes->data() + state->offset, length, data);
  state->offset += length;
  return CAIRO_STATUS_SUCCESS;
}

// A decoded PNG, read back with cairo's own decoder.
class DecodedPng {
 public:
  explicit DecodedPng(const std::string& bytes) {
    ReadState state{&bytes};
    surface_ =
        cairo_image_surface_create_from_png_stream(&ReadFromString, &state);
  }
  ~DecodedPng() { cairo_surface_destroy(surface_); }
  bool ok() const {
    return cairo_surface_status(surface_) == CAIRO_STATUS_SUCCESS;
  }
  int width() const { return cairo_image_surface_get_width(surface_); }
  int height() const { return cairo_image_surface_get_height(surface_); }
  Rgb Pixel(double x, double y) const {
    const unsigned char* data = cairo_image_surface_get_data(surface_);
    const int stride = cairo_image_surface_get_stride(surface_);
    const uint32_t pixel = *reinterpret_cast<const uint32_t*>(
        data + static_cast<int>(y) * stride + static_cast<int>(x) * 4);
    return {(pixel >> 16 & 0xFF) / 255.0, (pixel >> 8 & 0xFF) / 255.0,
            (pixel & 0xFF) / 255.0};
  }

 private:
  cairo_surface_t* surface_;
};

double Luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

// The layout the drawing uses for an 8x8 lake with a title: 16 px margin, a
// 28 px title band, 72 px cells (576 / 8 is capped at 72), a 32 px key under
// the grid and a 96 px legend beside it.
constexpr double kMargin = 16.0;
constexpr double kTitle = 28.0;
constexpr double kCell = 72.0;
constexpr double kKey = 32.0;
constexpr double kLegend = 96.0;

struct Course {
  Mdp mdp = BuildFrozenLake(FrozenLake8x8Map());
  PlanningResult planned = Plan(mdp, PlanningOptions{});
};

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
    EXPECT_EQ(
        StrFormat("#%02x%02x%02x", static_cast<int>(std::lround(c.r * 255)),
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

// The fill of each <rect class="cell">, by state, of the SVG picture of
// `values` on `scale` over `mdp`.
std::vector<std::string> CellFills(const Mdp& mdp,
                                   std::span<const double> values,
                                   ValueScale scale,
                                   pugi::xml_document& document) {
  GridPicture picture;
  picture.values = values;
  picture.scale = scale;
  EXPECT_TRUE(document.load_string(
      DrawGridPicture(mdp, picture, PictureFormat::kSvg).c_str()));
  std::vector<std::string> fills(mdp.num_states());
  for (const pugi::xpath_node& cell :
       document.select_nodes("/svg/rect[@class='cell']")) {
    fills.at(cell.node().attribute("data-state").as_int()) =
        cell.node().attribute("fill").as_string();
  }
  return fills;
}

// A signed scale runs from -m to m, m = max |x| = 2 here: 0 is RdBu's middle
// class, +-m its ends, +-m/5 the classes next to the middle; the colour bar's
// labels are symmetric with 0 in the middle. Holes in 72 px cells keep their
// value's colour (the 8x8 lake's holes are states 19, 29, 35, 41, 42, 46, 49,
// 52, 54, 59).
TEST(GridPicture, SignedValuesAreCentredOnZero) {
  const Course course;
  std::vector<double> reward(64, 0.0);
  reward[1] = 2.0;
  reward[2] = -2.0;
  reward[3] = 0.4;
  reward[4] = -0.4;
  reward[19] = -0.8;  // a hole
  reward[5] = 1e-300;
  pugi::xml_document document;
  const std::vector<std::string> fills =
      CellFills(course.mdp, reward, ValueScale::kSigned, document);
  EXPECT_EQ(fills[0], "#f7f7f7");
  EXPECT_EQ(fills[5], "#f7f7f7");
  EXPECT_EQ(fills[1], "#053061");
  EXPECT_EQ(fills[2], "#67001f");
  EXPECT_EQ(fills[3], "#d1e5f0");
  EXPECT_EQ(fills[4], "#fddbc7");
  EXPECT_EQ(fills[19], "#f4a582");
  std::vector<std::string> labels;
  for (const pugi::xpath_node& text :
       document.select_nodes("/svg/text[@text-anchor='start']")) {
    labels.push_back(text.node().child_value());
  }
  for (const char* label : {"-2", "-1", "0", "1", "2"}) {
    EXPECT_NE(std::find(labels.begin(), labels.end(), label), labels.end())
        << label;
  }
}

// All zero: every cell in the middle colour, no division by zero.
TEST(GridPicture, ASignedScaleOfZerosIsTheMiddleColour) {
  const Course course;
  const std::vector<double> zeros(64, 0.0);
  pugi::xml_document document;
  for (const std::string& fill :
       CellFills(course.mdp, zeros, ValueScale::kSigned, document)) {
    EXPECT_EQ(fill, "#f7f7f7");
  }
}

// Holes stay visible at every size. On 32x32 (18 px cells) each hole cell is
// filled with its scale's hole colour (black for viridis, #808080 for RdBu)
// and carries its dot; on 256x256 (2 px cells, a heat map) each hole's pixels
// have that colour, and no other cell's: the palette never reaches it. The
// key says what the colour means in both.
TEST(GridPicture, HolesAreMarkedOnLargeLakes) {
  for (const int side : {32, 256}) {
    SCOPED_TRACE(side);
    const LakeMap map = RandomLakeMap(side, side, 0.2, 7);
    const Mdp mdp = BuildFrozenLake(map);
    const GridLayout& grid = *mdp.grid();
    int holes = 0;
    for (int s = 0; s < mdp.num_states(); ++s) {
      holes += grid.cell_of_state(s) == 'H';
    }
    ASSERT_GT(holes, side * side / 10);
    for (const auto& [scale, hole] :
         {std::pair{ValueScale::kSequential, "#000000"},
          std::pair{ValueScale::kSigned, "#808080"}}) {
      // Values of both signs, holes the lowest as on the lake.
      std::vector<double> values(mdp.num_states());
      for (int s = 0; s < mdp.num_states(); ++s) {
        values[s] = grid.cell_of_state(s) == 'H' ? -1.0 : (s % 7) / 6.0;
      }
      pugi::xml_document document;
      const std::vector<std::string> fills =
          CellFills(mdp, values, scale, document);
      EXPECT_TRUE(
          document.select_node("/svg/text[.='hole (its value not shown)']"));
      const double cell = std::floor(576.0 / side);
      if (side == 32) {
        for (int s = 0; s < mdp.num_states(); ++s) {
          EXPECT_EQ(fills[s] == hole, grid.cell_of_state(s) == 'H') << s;
        }
        // One dot per hole, and one in the key.
        EXPECT_EQ(document.select_nodes("/svg/circle[@class='hole']").size(),
                  static_cast<size_t>(holes + 1));
        continue;
      }
      GridPicture picture;
      picture.values = values;
      picture.scale = scale;
      const DecodedPng png(DrawGridPicture(mdp, picture, PictureFormat::kPng));
      ASSERT_TRUE(png.ok());
      int marked = 0;
      for (int s = 0; s < mdp.num_states(); ++s) {
        const Rgb pixel = png.Pixel(kMargin + (s % side + 0.5) * cell,
                                    kMargin + (s / side + 0.5) * cell);
        const bool is_hole_colour =
            StrFormat("#%02x%02x%02x", static_cast<int>(pixel.r * 255 + 0.5),
                      static_cast<int>(pixel.g * 255 + 0.5),
                      static_cast<int>(pixel.b * 255 + 0.5)) == hole;
        EXPECT_EQ(is_hole_colour, grid.cell_of_state(s) == 'H') << s;
        marked += is_hole_colour;
      }
      EXPECT_EQ(marked, holes);
    }
  }
}

// The key shows each mark on the fill the grid gives its cells: on the map
// alone, the hole's and the goal's kind colours; with values on 18 px cells,
// the holes' fill.
TEST(GridPicture, TheKeyShowsMarksOnTheGridsFills) {
  const Course course;
  const Mdp large = BuildFrozenLake(RandomLakeMap(32, 32, 0.2, 7));
  const std::vector<double> values(large.num_states(), 0.25);
  for (const auto& [mdp, shown, kinds] :
       {std::tuple{&course.mdp, std::span<const double>(), "HG"},
        std::tuple{&large, std::span<const double>(values), "H"}}) {
    pugi::xml_document document;
    const std::vector<std::string> fills =
        CellFills(*mdp, shown, ValueScale::kSequential, document);
    std::vector<std::string> icons;
    for (const pugi::xpath_node& rect :
         document.select_nodes("/svg/rect[not(@class)][@width='20']")) {
      icons.push_back(rect.node().attribute("fill").as_string());
    }
    for (const char kind : std::string(kinds)) {
      int s = 0;
      while (mdp->grid()->cell_of_state(s) != kind) ++s;
      EXPECT_NE(std::find(icons.begin(), icons.end(), fills[s]), icons.end())
          << kind << " " << fills[s];
    }
  }
}

// Frames stay visible on cells of a few pixels: at least 8 px wide, centred
// on their cell, one per framed state, over the heat map too.
TEST(GridPicture, FramesStayVisibleOnSmallCells) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(256, 256, 0.1, 3));
  std::vector<double> values(mdp.num_states(), 0.5);
  const std::vector<int> framed = {0, 1000, 65535};
  GridPicture picture;
  picture.values = values;
  picture.framed_states = framed;
  picture.framed_label = "framed";
  pugi::xml_document document;
  ASSERT_TRUE(document.load_string(
      DrawGridPicture(mdp, picture, PictureFormat::kSvg).c_str()));
  const pugi::xpath_node_set frames =
      document.select_nodes("/svg/rect[@class='framed']");
  ASSERT_EQ(frames.size(), framed.size());
  constexpr double kCell = 2.0;  // 576 / 256, rounded down
  for (size_t k = 0; k < framed.size(); ++k) {
    const pugi::xml_node frame = frames[k].node();
    const double width = frame.attribute("width").as_double() +
                         frame.attribute("stroke-width").as_double();
    EXPECT_GE(width, 8.0);
    const double centre_x = frame.attribute("x").as_double() +
                            frame.attribute("width").as_double() / 2;
    const double centre_y = frame.attribute("y").as_double() +
                            frame.attribute("height").as_double() / 2;
    EXPECT_NEAR(centre_x, kMargin + (framed[k] % 256 + 0.5) * kCell, 1e-6);
    EXPECT_NEAR(centre_y, kMargin + (framed[k] / 256 + 0.5) * kCell, 1e-6);
  }
}

// The cells' colours follow the order of the values: a brighter cell centre
// has a larger value. Sampled at (0.75, 0.25) of each cell, where no mark,
// arrow, letter or number is drawn.
TEST(GridPicture, PngCellColoursFollowTheValues) {
  const Course course;
  GridPicture picture;
  picture.title = "Values";
  picture.values = course.planned.values;
  picture.policy = &course.planned.policy;
  const DecodedPng png(
      DrawGridPicture(course.mdp, picture, PictureFormat::kPng));
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png.width(), static_cast<int>(2 * kMargin + 8 * kCell + kLegend));
  EXPECT_EQ(png.height(),
            static_cast<int>(kMargin + kTitle + 8 * kCell + kKey + kMargin));
  std::vector<double> luminance(64);
  for (int s = 0; s < 64; ++s) {
    luminance[s] =
        Luminance(png.Pixel(kMargin + (s % 8 + 0.75) * kCell,
                            kMargin + kTitle + (s / 8 + 0.25) * kCell));
  }
  const std::vector<double>& v = course.planned.values;
  for (int s = 0; s < 64; ++s) {
    for (int t = 0; t < 64; ++t) {
      // Values closer than one 8-bit colour step may round to one colour.
      if (v[s] > v[t] + 0.01) {
        EXPECT_GT(luminance[s], luminance[t]) << s << " " << t;
      }
    }
  }
}

// Holes carry a dot centred at (0.16, 0.16) of the cell, drawn in the contrast
// colour (black or white, whichever differs from the cell); free cells have
// nothing there. The goal carries a square border at 0.1 of a cell inside its
// edge.
TEST(GridPicture, HolesAndTheGoalCarryTheirMarks) {
  const Course course;
  GridPicture picture;
  picture.values = course.planned.values;
  const DecodedPng png(
      DrawGridPicture(course.mdp, picture, PictureFormat::kPng));
  ASSERT_TRUE(png.ok());
  const GridLayout& grid = *course.mdp.grid();
  const auto is_black_or_white = [](Rgb c) {
    return (c.r < 0.02 && c.g < 0.02 && c.b < 0.02) ||
           (c.r > 0.98 && c.g > 0.98 && c.b > 0.98);
  };
  int holes = 0;
  for (int s = 0; s < 64; ++s) {
    const double x = kMargin + (s % 8) * kCell;
    const double y = kMargin + (s / 8) * kCell;
    const Rgb dot = png.Pixel(x + 0.16 * kCell, y + 0.16 * kCell);
    if (grid.cell_of_state(s) == 'H') {
      ++holes;
      EXPECT_TRUE(is_black_or_white(dot)) << s;
    } else if (grid.cell_of_state(s) == 'F') {
      EXPECT_FALSE(is_black_or_white(dot)) << s;
    }
    if (grid.cell_of_state(s) == 'G') {
      EXPECT_TRUE(
          is_black_or_white(png.Pixel(x + 0.5 * kCell, y + 0.12 * kCell)));
    }
  }
  EXPECT_EQ(holes, 10);
}

TEST(GridPicture, SvgHasOneCellElementPerState) {
  const Course course;
  GridPicture picture;
  picture.values = course.planned.values;
  picture.policy = &course.planned.policy;
  const std::string svg =
      DrawGridPicture(course.mdp, picture, PictureFormat::kSvg);
  pugi::xml_document document;
  ASSERT_TRUE(document.load_string(svg.c_str())) << svg.substr(0, 200);
  const pugi::xpath_node_set cells =
      document.select_nodes("/svg/rect[@class='cell']");
  ASSERT_EQ(cells.size(), 64u);
  std::vector<bool> seen(64, false);
  for (const pugi::xpath_node& cell : cells) {
    seen[cell.node().attribute("data-state").as_int()] = true;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), 64);
  // One arrow per non-terminal state (the goal has none); a dot per hole, and
  // one more in the key under the grid.
  EXPECT_EQ(document.select_nodes("/svg/polygon[@class='arrow']").size(), 63u);
  EXPECT_EQ(document.select_nodes("/svg/circle[@class='hole']").size(), 11u);
}

// Framed states get one vermillion frame each, at their cell, and a key
// entry; a framed state that is not a state is refused.
TEST(GridPicture, FramesTheStatesItIsGiven) {
  const Course course;
  const std::vector<int> framed = {0, 9, 62};
  GridPicture picture;
  picture.values = course.planned.values;
  picture.framed_states = framed;
  picture.framed_label = "framed";
  pugi::xml_document document;
  ASSERT_TRUE(document.load_string(
      DrawGridPicture(course.mdp, picture, PictureFormat::kSvg).c_str()));
  const pugi::xpath_node_set frames =
      document.select_nodes("/svg/rect[@class='framed']");
  ASSERT_EQ(frames.size(), framed.size());
  for (size_t k = 0; k < framed.size(); ++k) {
    // A frame sits inside its cell: its left edge within the cell's column.
    const double x = frames[k].node().attribute("x").as_double();
    const double y = frames[k].node().attribute("y").as_double();
    EXPECT_EQ(static_cast<int>((x - kMargin) / kCell), framed[k] % 8) << k;
    EXPECT_EQ(static_cast<int>((y - kMargin) / kCell), framed[k] / 8) << k;
  }
  const std::vector<int> outside = {64};
  picture.framed_states = outside;
  EXPECT_THROW(DrawGridPicture(course.mdp, picture, PictureFormat::kPng),
               InvalidInput);
}

// Cells of one pixel: the grid becomes one image, the same size in both
// formats, with the values' colours pixel for pixel.
TEST(GridPicture, LargeGridsBecomeAHeatMap) {
  const Mdp mdp = BuildFrozenLake(RandomLakeMap(600, 600, 0.2, 1));
  GridPicture picture;
  std::vector<double> values(mdp.num_states());
  for (int s = 0; s < mdp.num_states(); ++s) values[s] = s % 600;
  picture.values = values;
  const DecodedPng png(DrawGridPicture(mdp, picture, PictureFormat::kPng));
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png.width(), static_cast<int>(2 * kMargin + 600 + kLegend));
  // Along a row whose two ends are no holes (holes are black).
  const GridLayout& grid = *mdp.grid();
  int row = 0;
  while (grid.cell_of_state(row * 600) == 'H' ||
         grid.cell_of_state(row * 600 + 599) == 'H') {
    ++row;
  }
  EXPECT_GT(Luminance(png.Pixel(kMargin + 599.5, kMargin + row + 0.5)),
            Luminance(png.Pixel(kMargin + 0.5, kMargin + row + 0.5)));
  const std::string svg = DrawGridPicture(mdp, picture, PictureFormat::kSvg);
  pugi::xml_document document;
  ASSERT_TRUE(document.load_string(svg.c_str()));
  EXPECT_EQ(document.select_nodes("/svg/image[@class='cells']").size(), 1u);
  EXPECT_EQ(document.select_nodes("/svg/rect[@class='cell']").size(), 0u);
}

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
    SCOPED_TRACE(StrFormat("[%.17g, %.17g]", low, high));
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

TEST(Curves, MismatchedLengthsAreRefused) {
  CurvePicture picture;
  EXPECT_THROW(DrawCurves(picture, PictureFormat::kPng), InvalidInput);
  picture.curves.push_back({"short", {1, 2, 3}, {1, 2}});
  EXPECT_THROW(DrawCurves(picture, PictureFormat::kPng), InvalidInput);
}

TEST(GridPicture, BadRequestsAreRefused) {
  const Course course;
  EXPECT_THROW(PictureFormatOfPath("values.jpg"), InvalidInput);
  EXPECT_THROW(PictureFormatOfPath("values"), InvalidInput);
  EXPECT_EQ(PictureFormatOfPath("a/b.SVG"), PictureFormat::kSvg);
  GridPicture picture;
  const std::vector<double> short_values(3, 0.0);
  picture.values = short_values;
  EXPECT_THROW(DrawGridPicture(course.mdp, picture, PictureFormat::kPng),
               InvalidInput);
  const Mdp no_grid = testing::Corridor(4);
  EXPECT_THROW(DrawGridPicture(no_grid, GridPicture{}, PictureFormat::kSvg),
               InvalidInput);
}

}  // namespace
}  // namespace bellman
