#ifndef BELLMAN_TESTS_COMPASS_WORLD_H_
#define BELLMAN_TESTS_COMPASS_WORLD_H_

#include <string>
#include <utility>
#include <vector>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/mdp_builder.h"

namespace bellman::testing {

// A made-up grid world that shares nothing with the lake: six kinds of cell
// on a meadow, and nine actions, the eight compass directions from north
// clockwise and staying put, each moving one step where it points (staying
// put at the edge). Entering an exit pays 1 and ends the episode. The cells
// repeat `pattern` row-major; the default makes the 3x4 grid
//   . . W *
//   ~ . B X
//   . . ~ .
// For the tests of pictures and text grids: its kinds and arrows are its own.
inline constexpr int kCompassActions = 9;
inline constexpr char kCompassPattern[] = "..W*~.BX..~.";

inline GridLayout CompassLayout(int rows, int cols,
                                const std::string& pattern = kCompassPattern) {
  GridLayout grid{.rows = rows, .cols = cols};
  for (int s = 0; s < rows * cols; ++s) {
    grid.cells.push_back(pattern[s % pattern.size()]);
  }
  grid.kinds = {{.symbol = '.', .name = "meadow", .fill = {0.80, 0.92, 0.75}},
                {.symbol = 'W',
                 .name = "wall",
                 .fill = {0.40, 0.40, 0.42},
                 .mark = CellMark::kCross},
                {.symbol = '*',
                 .name = "coin",
                 .fill = {0.95, 0.75, 0.10},
                 .mark = CellMark::kDot},
                {.symbol = 'B', .name = "beacon", .fill = {0.60, 0.30, 0.70}},
                {.symbol = 'X',
                 .name = "exit",
                 .legend = "exit (terminal)",
                 .fill = {0.20, 0.50, 0.90},
                 .mark = CellMark::kBorder},
                {.symbol = '~',
                 .name = "swamp",
                 .fill = {0.35, 0.25, 0.10},
                 .mark = CellMark::kFlag,
                 .always_visible = true}};
  grid.arrows = {{"↑", '^', 0, -1}, {"↗", '/', 1, -1},  {"→", '>', 1, 0},
                 {"↘", '\\', 1, 1}, {"↓", 'v', 0, 1},   {"↙", ',', -1, 1},
                 {"←", '<', -1, 0}, {"↖", '`', -1, -1}, {"·", '.', 0, 0}};
  return grid;
}

inline Mdp CompassWorld(int rows = 3, int cols = 4,
                        const std::string& pattern = kCompassPattern) {
  GridLayout grid = CompassLayout(rows, cols, pattern);
  MdpBuilder builder(rows * cols, kCompassActions);
  for (int a = 0; a < kCompassActions; ++a) {
    const int dx = static_cast<int>(grid.arrows[a].dx);
    const int dy = static_cast<int>(grid.arrows[a].dy);
    for (int s = 0; s < rows * cols; ++s) {
      if (grid.cells[s] == 'X') continue;
      int row = s / cols + dy;
      int col = s % cols + dx;
      if (row < 0 || row >= rows || col < 0 || col >= cols) {
        row = s / cols;
        col = s % cols;
      }
      const int next = row * cols + col;
      builder.AddTransition(s, a, next, 1.0, grid.cells[next] == 'X' ? 1 : 0);
    }
  }
  for (int s = 0; s < rows * cols; ++s) {
    if (grid.cells[s] == 'X') builder.SetTerminal(s);
  }
  builder.SetGrid(std::move(grid));
  return std::move(builder).Build();
}

}  // namespace bellman::testing

#endif  // BELLMAN_TESTS_COMPASS_WORLD_H_
