#include "bellman/mdp/grid_layout.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/tests/compass_world.h"

namespace bellman {
namespace {

using ::bellman::testing::CompassLayout;
using ::bellman::testing::kCompassActions;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(GridLayoutTest, AWorldsOwnKindsAndArrowsAreValid) {
  const GridLayout grid = CompassLayout(3, 4);
  std::string error;
  EXPECT_TRUE(grid.IsValid(12, kCompassActions, &error)) << error;
  EXPECT_EQ(grid.ground().name, "meadow");
  EXPECT_EQ(grid.kind_of_state(2).name, "wall");
  EXPECT_EQ(grid.kind_of_state(7).name, "exit");
  EXPECT_EQ(grid.kind_of_state(10).name, "swamp");
}

struct LayoutErrorCase {
  std::string name;
  std::function<void(GridLayout&)> spoil;
  std::string message;
};

class GridLayoutErrorTest : public ::testing::TestWithParam<LayoutErrorCase> {};

// Each problem is named, with the kind, the cell or the action it lies in.
TEST_P(GridLayoutErrorTest, NamesTheFirstProblem) {
  GridLayout grid = CompassLayout(3, 4);
  GetParam().spoil(grid);
  std::string error;
  EXPECT_FALSE(grid.IsValid(12, kCompassActions, &error));
  EXPECT_EQ(error, GetParam().message);
}

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

INSTANTIATE_TEST_SUITE_P(
    Cases, GridLayoutErrorTest,
    ::testing::Values(
        LayoutErrorCase{"Shape", [](GridLayout& g) { g.rows = 4; },
                        "grid layout 4x4 does not match 12 states"},
        LayoutErrorCase{"NoKinds", [](GridLayout& g) { g.kinds.clear(); },
                        "grid layout declares no cell kinds"},
        LayoutErrorCase{
            "SymbolNotPrintable",
            [](GridLayout& g) { g.kinds[3].symbol = ' '; },
            "grid cell kind byte 0x20: a symbol must be printable ASCII"},
        LayoutErrorCase{"SymbolTwice",
                        [](GridLayout& g) { g.kinds[3].symbol = 'W'; },
                        "grid cell kind 'W' is declared twice"},
        LayoutErrorCase{
            "NameOfTwoWords",
            [](GridLayout& g) { g.kinds[1].name = "high wall"; },
            "grid cell kind 'W': its name must be one word of letters, "
            "digits, '-' or '_', got 'high wall'"},
        LayoutErrorCase{"NoName", [](GridLayout& g) { g.kinds[0].name = ""; },
                        "grid cell kind '.': its name must be one word of "
                        "letters, digits, '-' or '_', got ''"},
        LayoutErrorCase{
            "FillAboveOne", [](GridLayout& g) { g.kinds[2].fill.g = 1.5; },
            "grid cell kind '*': its fill's components must be in [0, 1]"},
        LayoutErrorCase{
            "FillNaN", [](GridLayout& g) { g.kinds[2].fill.b = kNaN; },
            "grid cell kind '*': its fill's components must be in [0, 1]"},
        LayoutErrorCase{
            "UnknownMark",
            [](GridLayout& g) { g.kinds[1].mark = static_cast<CellMark>(17); },
            "grid cell kind 'W': mark 17 is none of CellMark's"},
        LayoutErrorCase{"MarkedGround",
                        [](GridLayout& g) { g.kinds[0].mark = CellMark::kDot; },
                        "grid cell kind '.' is the ground (the first kind): "
                        "it has no mark and is not always visible"},
        LayoutErrorCase{"AlwaysVisibleGround",
                        [](GridLayout& g) { g.kinds[0].always_visible = true; },
                        "grid cell kind '.' is the ground (the first kind): "
                        "it has no mark and is not always visible"},
        LayoutErrorCase{
            "TwoAlwaysVisible",
            [](GridLayout& g) { g.kinds[2].always_visible = true; },
            "grid cell kinds '*' and '~' are both always visible; at most "
            "one can be, as the value palettes leave one colour free"},
        LayoutErrorCase{"UndeclaredCell",
                        [](GridLayout& g) { g.cells[5] = 'Q'; },
                        "grid cell (1,1) is 'Q', which is none of the "
                        "layout's cell kinds"},
        LayoutErrorCase{"UndeclaredByte",
                        [](GridLayout& g) { g.cells[11] = '\0'; },
                        "grid cell (2,3) is byte 0x00, which is none of the "
                        "layout's cell kinds"},
        LayoutErrorCase{"ArrowMissing",
                        [](GridLayout& g) { g.arrows.pop_back(); },
                        "8 action arrows for 9 actions"},
        LayoutErrorCase{
            "GlyphEmpty", [](GridLayout& g) { g.arrows[0].glyph = ""; },
            "action 0: its arrow glyph must be one character, got ''"},
        LayoutErrorCase{
            "GlyphOfTwoCharacters",
            [](GridLayout& g) { g.arrows[4].glyph = "↓↓"; },
            "action 4: its arrow glyph must be one character, got '↓↓'"},
        LayoutErrorCase{
            "AsciiNotPrintable",
            [](GridLayout& g) { g.arrows[8].ascii = '\n'; },
            "action 8: its ASCII arrow must be printable, got byte 0x0a"},
        LayoutErrorCase{"DirectionInfinite",
                        [](GridLayout& g) { g.arrows[1].dx = kInf; },
                        "action 1: its arrow's direction must be finite"}),
    [](const ::testing::TestParamInfo<LayoutErrorCase>& info) {
      return info.param.name;
    });

// The builder refuses a model whose layout is not valid, in its context.
TEST(GridLayoutTest, TheBuilderChecksTheLayout) {
  MdpBuilder builder(12, kCompassActions - 1);
  for (int a = 0; a < kCompassActions - 1; ++a) {
    for (int s = 0; s < 12; ++s) builder.AddTransition(s, a, s, 1.0, 0.0);
  }
  builder.SetContext("compass");
  builder.SetGrid(CompassLayout(3, 4));
  EXPECT_THAT([&] { std::move(builder).Build(); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("compass: 9 action arrows for 8 actions")));
}

}  // namespace
}  // namespace bellman
