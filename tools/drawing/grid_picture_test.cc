#include "bellman/tools/drawing/grid_picture.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "bellman/algorithms/planning/planning.h"
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tests/compass_world.h"
#include "bellman/tests/decoded_png.h"
#include "bellman/tests/random_mdp.h"
#include "bellman/tests/svg_points.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

using ::bellman::testing::DecodedPng;
using ::bellman::testing::Luminance;
using ::bellman::testing::SvgPoints;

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
            internal::StrFormat("#%02x%02x%02x",
                                static_cast<int>(pixel.r * 255 + 0.5),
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

// A world of its own (tests/compass_world.h): six kinds of cell, nine
// actions. Its 3x4 grid draws in 72 px cells.

// The colour an SVG writes for `c`, computed here: each component rounded to
// the nearest of 256 steps.
std::string Hex(Rgb c) {
  return internal::StrFormat("#%02x%02x%02x",
                             static_cast<int>(std::lround(c.r * 255)),
                             static_cast<int>(std::lround(c.g * 255)),
                             static_cast<int>(std::lround(c.b * 255)));
}

std::vector<std::string> Texts(const pugi::xml_document& document,
                               const char* query) {
  std::vector<std::string> texts;
  for (const pugi::xpath_node& node : document.select_nodes(query)) {
    texts.push_back(node.node().child_value());
  }
  return texts;
}

// On the map alone every cell has its kind's fill, every marked kind's mark
// carries its name as class (once per cell and once in the key), and the key
// lists every kind but the meadow, in the world's order and words, each icon
// in its kind's fill: the beacon, unmarked, by its fill alone.
TEST(GridPicture, AWorldsOwnKindsGiveTheFillsMarksAndKey) {
  const Mdp mdp = testing::CompassWorld();
  const GridLayout& grid = *mdp.grid();
  pugi::xml_document document;
  const std::vector<std::string> fills =
      CellFills(mdp, {}, ValueScale::kSequential, document);
  for (int s = 0; s < 12; ++s) {
    EXPECT_EQ(fills[s], Hex(grid.kind_of_state(s).fill)) << s;
  }
  EXPECT_EQ(Texts(document, "/svg/text[@text-anchor='start']"),
            (std::vector<std::string>{"wall", "coin", "beacon",
                                      "exit (terminal)", "swamp"}));
  std::vector<std::string> icons;
  for (const pugi::xpath_node& rect :
       document.select_nodes("/svg/rect[not(@class)][@width='20']")) {
    icons.push_back(rect.node().attribute("fill").as_string());
  }
  EXPECT_EQ(icons, (std::vector<std::string>{
                       Hex(grid.kinds[1].fill), Hex(grid.kinds[2].fill),
                       Hex(grid.kinds[3].fill), Hex(grid.kinds[4].fill),
                       Hex(grid.kinds[5].fill)}));
  // Cells of each kind in the 3x4 pattern "..W*~.BX..~.".
  for (const auto& [query, count] :
       {std::pair{"/svg/polygon[@class='wall']", 1 + 1},
        std::pair{"/svg/circle[@class='coin']", 1 + 1},
        std::pair{"/svg/rect[@class='exit']", 1 + 1},
        std::pair{"/svg/polygon[@class='swamp']", 2 + 1},
        std::pair{"//*[@class='beacon']", 0},
        std::pair{"//*[@class='meadow']", 0}}) {
    EXPECT_EQ(document.select_nodes(query).size(), static_cast<size_t>(count))
        << query;
  }
  // The exit is terminal: its symbol in its cell, in bold.
  EXPECT_EQ(Texts(document, "/svg/text[@font-weight='bold']"),
            (std::vector<std::string>{"X"}));
}

// The PNG shows the same fills: sampled at (0.75, 0.75) of each cell, clear
// of marks, symbols and arrows. Cairo keeps 16 bits a channel before writing
// 8, so a channel may differ from the declared fill by one 8-bit step.
TEST(GridPicture, AWorldsOwnFillsInPng) {
  const Mdp mdp = testing::CompassWorld();
  const DecodedPng png(
      DrawGridPicture(mdp, GridPicture{}, PictureFormat::kPng));
  ASSERT_TRUE(png.ok());
  for (int s = 0; s < 12; ++s) {
    const Rgb pixel = png.Pixel(kMargin + (s % 4 + 0.75) * kCell,
                                kMargin + (s / 4 + 0.75) * kCell);
    const Rgb fill = mdp.grid()->kind_of_state(s).fill;
    EXPECT_NEAR(pixel.r, fill.r, 1.0 / 255) << s;
    EXPECT_NEAR(pixel.g, fill.g, 1.0 / 255) << s;
    EXPECT_NEAR(pixel.b, fill.b, 1.0 / 255) << s;
  }
}

// With values the fills are the values', so only marks tell the kinds apart:
// the unmarked beacon leaves the key, and the icons sit on the meadow's fill.
// In cells under kMinVisibleMarkCellPixels (40x40: 14 px) the swamp, the
// always-visible kind, is filled black on viridis, and no other cell is.
TEST(GridPicture, AWorldsAlwaysVisibleKindOnValues) {
  for (const int side : {3, 40}) {
    SCOPED_TRACE(side);
    const Mdp mdp = testing::CompassWorld(side, side + 1);
    std::vector<double> values(mdp.num_states());
    for (int s = 0; s < mdp.num_states(); ++s) values[s] = (s % 5) / 4.0;
    pugi::xml_document document;
    const std::vector<std::string> fills =
        CellFills(mdp, values, ValueScale::kSequential, document);
    const GridLayout& grid = *mdp.grid();
    const bool filled = side == 40;
    EXPECT_EQ(
        Texts(document, "/svg/text[@text-anchor='start'][not(@font-weight)]"),
        (std::vector<std::string>{
            "wall", "coin", "exit (terminal)",
            filled ? "swamp (its value not shown)" : "swamp", "0", "0.25",
            "0.5", "0.75", "1"}));
    std::vector<std::string> icons;
    for (const pugi::xpath_node& rect :
         document.select_nodes("/svg/rect[not(@class)][@width='20']")) {
      icons.push_back(rect.node().attribute("fill").as_string());
    }
    const std::string meadow = Hex(grid.ground().fill);
    EXPECT_EQ(icons, (std::vector<std::string>{meadow, meadow, meadow,
                                               filled ? "#000000" : meadow}));
    for (int s = 0; s < mdp.num_states(); ++s) {
      const bool swamp = grid.kind_of_state(s).name == "swamp";
      EXPECT_EQ(fills[s] == "#000000", filled && swamp) << s;
    }
  }
}

// Every non-terminal cell gets the arrow its action declares: a polygon whose
// tip lies from its tail in the declared direction, diagonals as long as the
// rest (0.56 of a cell), centred on the cell; staying put is a dot in the
// middle. The SVG's 6 significant digits put coordinates within 5e-4 px.
TEST(GridPicture, AWorldsOwnArrowsPointWhereItsActionsGo) {
  const Mdp mdp = testing::CompassWorld();
  const GridLayout& grid = *mdp.grid();
  DeterministicPolicy policy(12);
  for (int s = 0; s < 12; ++s) policy[s] = s % testing::kCompassActions;
  GridPicture picture;
  picture.policy = &policy;
  pugi::xml_document document;
  ASSERT_TRUE(document.load_string(
      DrawGridPicture(mdp, picture, PictureFormat::kSvg).c_str()));
  const auto state_at = [](double x, double y) {
    return static_cast<int>((y - kMargin) / kCell) * 4 +
           static_cast<int>((x - kMargin) / kCell);
  };
  const auto centre_of = [](int s) {
    return std::pair{kMargin + (s % 4 + 0.5) * kCell,
                     kMargin + (s / 4 + 0.5) * kCell};
  };
  std::vector<int> arrows(12, 0);
  for (const pugi::xpath_node& arrow :
       document.select_nodes("/svg/polygon[@class='arrow']")) {
    const auto points = SvgPoints(arrow.node());
    ASSERT_EQ(points.size(), 7u);
    const double tail_x = (points[0].first + points[6].first) / 2;
    const double tail_y = (points[0].second + points[6].second) / 2;
    const auto [tip_x, tip_y] = points[3];
    const int s = state_at((tail_x + tip_x) / 2, (tail_y + tip_y) / 2);
    ASSERT_TRUE(s >= 0 && s < 12);
    ++arrows[s];
    const ActionArrow& declared = grid.arrows[policy[s]];
    EXPECT_NEAR(std::atan2(tip_y - tail_y, tip_x - tail_x),
                std::atan2(declared.dy, declared.dx), 1e-4)
        << s;
    EXPECT_NEAR(std::hypot(tip_x - tail_x, tip_y - tail_y), 0.56 * kCell, 2e-3)
        << s;
    EXPECT_NEAR((tail_x + tip_x) / 2, centre_of(s).first, 2e-3) << s;
    EXPECT_NEAR((tail_y + tip_y) / 2, centre_of(s).second, 2e-3) << s;
  }
  for (const pugi::xpath_node& dot :
       document.select_nodes("/svg/circle[@class='arrow']")) {
    const double x = dot.node().attribute("cx").as_double();
    const double y = dot.node().attribute("cy").as_double();
    const int s = state_at(x, y);
    ASSERT_TRUE(s >= 0 && s < 12);
    ++arrows[s];
    EXPECT_EQ(grid.arrows[policy[s]].glyph, "·") << s;
    EXPECT_NEAR(x, centre_of(s).first, 1e-3);
    EXPECT_NEAR(y, centre_of(s).second, 1e-3);
    EXPECT_GT(dot.node().attribute("r").as_double(), 0.0);
  }
  for (int s = 0; s < 12; ++s) {
    EXPECT_EQ(arrows[s], mdp.is_terminal(s) ? 0 : 1) << s;
  }
  // Nine actions have nine arrows: a tenth is refused.
  policy[0] = testing::kCompassActions;
  EXPECT_THAT([&] { DrawGridPicture(mdp, picture, PictureFormat::kSvg); },
              ::testing::ThrowsMessage<InvalidInput>(
                  "action 9 has no arrow: this grid draws actions 0 to 8"));
}

TEST(GridPicture, BadRequestsAreRefused) {
  const Course course;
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
