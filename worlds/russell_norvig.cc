#include "bellman/worlds/russell_norvig.h"

#include <array>
#include <string>
#include <vector>

#include "bellman/mdp/base/strings.h"
#include "bellman/mdp/grid_layout.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/worlds/frozen_lake.h"

namespace bellman {
namespace {

constexpr int kRows = 3;
constexpr int kCols = 4;
constexpr double kStepReward = -0.04;
constexpr double kIntended = 0.8;
constexpr double kSideways = 0.1;
// Rows from the top, as the grid layout counts them.
constexpr char kCells[kRows * kCols + 1] =
    "...+"
    ".#.-"
    "S...";

bool IsWall(int row, int col) { return kCells[row * kCols + col] == '#'; }

double ArrivalReward(char cell) {
  if (cell == '+') return 1.0;
  if (cell == '-') return -1.0;
  return 0.0;
}

GridLayout RussellNorvigLayout() {
  constexpr Rgb kFloor{0.93, 0.93, 0.90};
  std::vector<CellKind> kinds = {
      {.symbol = '.', .name = "square", .fill = kFloor},
      {.symbol = 'S', .name = "start", .fill = kFloor, .mark = CellMark::kFlag},
      {.symbol = '#',
       .name = "wall",
       .fill = {0.35, 0.35, 0.35},
       .always_visible = true},
      {.symbol = '+',
       .name = "plus",
       .legend = "+1 (terminal)",
       .fill = {0.40, 0.75, 0.40},
       .mark = CellMark::kBorder,
       .goal = true},
      {.symbol = '-',
       .name = "minus",
       .legend = "-1 (terminal)",
       .fill = {0.85, 0.35, 0.30},
       .mark = CellMark::kCross}};
  return {kRows, kCols, std::vector<char>(kCells, kCells + kRows * kCols),
          std::move(kinds), LakeActionArrows()};
}

}  // namespace

Mdp BuildRussellNorvig4x3() {
  constexpr int S = kRows * kCols;
  const std::vector<ActionArrow> steps = LakeActionArrows();
  MdpBuilder builder(S, kNumLakeActions);
  std::vector<std::string> names(S);
  for (int row = 0; row < kRows; ++row) {
    for (int col = 0; col < kCols; ++col) {
      const int s = row * kCols + col;
      names[s] = internal::StrFormat("(%d,%d)", col + 1, kRows - row);
      const char cell = kCells[s];
      if (cell == '#' || cell == '+' || cell == '-') {
        builder.SetTerminal(s);
        continue;
      }
      for (int a = 0; a < kNumLakeActions; ++a) {
        // The intended direction, then the two perpendicular ones.
        const std::array<int, 3> directions = {a, (a + 1) % kNumLakeActions,
                                               (a + 3) % kNumLakeActions};
        const std::array<double, 3> probabilities = {kIntended, kSideways,
                                                     kSideways};
        for (int k = 0; k < 3; ++k) {
          int to_row = row + static_cast<int>(steps[directions[k]].dy);
          int to_col = col + static_cast<int>(steps[directions[k]].dx);
          if (to_row < 0 || to_row >= kRows || to_col < 0 || to_col >= kCols ||
              IsWall(to_row, to_col)) {
            to_row = row;
            to_col = col;
          }
          const int next = to_row * kCols + to_col;
          builder.AddTransition(s, a, next, probabilities[k],
                                kStepReward + ArrivalReward(kCells[next]));
        }
      }
    }
  }
  builder.SetStartState((kRows - 1) * kCols);
  builder.SetStateNames(std::move(names));
  builder.SetActionNames({"left", "down", "right", "up"});
  builder.SetGrid(RussellNorvigLayout());
  return std::move(builder).Build();
}

World RussellNorvigWorld() {
  return World{
      .name = "aima4x3",
      .description =
          "Russell & Norvig's 4x3 world (AIMA ch. 17): "
          "+1 and -1 terminal, -0.04 a step; try --gamma 1",
      .build = [](const ParameterValues&) { return BuildRussellNorvig4x3(); }};
}

}  // namespace bellman
