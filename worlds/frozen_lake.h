#ifndef BELLMAN_WORLDS_FROZEN_LAKE_H_
#define BELLMAN_WORLDS_FROZEN_LAKE_H_

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/mdp/grid_layout.h"
#include "bellman/mdp/mdp.h"

namespace bellman {

// Actions of every FrozenLake world, in the course's (and Gymnasium's) order.
enum LakeAction : int { kLeft = 0, kDown = 1, kRight = 2, kUp = 3 };
inline constexpr int kNumLakeActions = 4;
inline constexpr std::array<const char*, kNumLakeActions> kLakeActionNames = {
    "left", "down", "right", "up"};

// How the lake's actions draw, and the grid step each intends: an arrow
// along it (dx the column step, dy the row step, rows growing downwards).
// Other compass worlds move and draw alike.
std::vector<ActionArrow> LakeActionArrows();

// A lake map: rows of 'S' (start, exactly one), 'F' (frozen), 'H' (hole) and
// 'G' (goal, at least one). Rectangular maps are allowed; state = row * cols +
// col with row 0 at the top.
struct LakeMap {
  int rows = 0;
  int cols = 0;
  std::vector<char> cells;  // row-major

  char cell(int row, int col) const { return cells[row * cols + col]; }
  int num_cells() const { return rows * cols; }
  int start_state() const;

  // One row per line, as Parse reads it.
  std::string ToText() const;

  // Parses map text: one row per line; blank lines and everything from '#' to
  // the end of a line are ignored; spaces and tabs inside a row are ignored (so
  // "S F F" reads as "SFF"); lines may end in CRLF, and a UTF-8 byte order
  // mark before the first row is skipped. Errors name `source`, the line and
  // the column: "lake.txt:3:5: unknown cell 'X' (expected S, F, H or G)".
  static LakeMap Parse(std::string_view text, const std::string& source);
  // Reads and parses a file; a missing or unreadable file names the path and
  // why.
  static LakeMap FromFile(const std::string& path);
  // From rows such as {"SFFF", "FHFH", "FFFH", "HFFG"}.
  static LakeMap FromRows(const std::vector<std::string>& rows);
};

// The course's 8x8 map and the classic 4x4 one.
LakeMap FrozenLake8x8Map();
LakeMap FrozenLake4x4Map();

// A rows x cols map with S at the top-left corner and G at the bottom-right,
// every other cell a hole with probability `hole_probability`, drawn again
// (from the same seeded stream) until a path of non-hole cells joins S to G, as
// Gymnasium's generate_random_map does. Throws InvalidInput when the arguments
// are out of range or no solvable map turned up in `max_attempts` draws, or in
// as many as make 10^8 cells (at least one) when that is fewer (p too high for
// the size).
LakeMap RandomLakeMap(int rows, int cols, double hole_probability,
                      uint64_t seed, int max_attempts = 10000);

// True if a path of 4-neighbour steps over non-hole cells joins S to some G.
bool GoalReachableAvoidingHoles(const LakeMap& map);

// Peak memory, per cell, of building a lake's model and solving it by value
// iteration: 20 bytes for each of up to 12 stored outcomes (next state,
// probability, reward), 4 row offsets and 4 expected rewards, the start
// distribution, the cell and terminal flags, and the solver's two value
// arrays and policy. bench/README.md measured 332 MB for a 1024 x 1024 lake,
// 317 bytes per cell.
inline constexpr int64_t kLakeBytesPerCell = 320;

// How the lake moves and pays. The defaults are the course's.
struct FrozenLakeDynamics {
  // The intended direction happens with this probability; each perpendicular
  // one with (1 - p) / 2. The course uses 0.5; Gymnasium's slippery lake 1/3.
  double success_probability = 0.5;
  // Paid on arrival in a cell of each kind. A wall bump re-enters the same cell
  // and pays its reward again (a bump inside a hole pays -1 again).
  double reward_start = 0.0;
  double reward_frozen = 0.0;
  double reward_hole = -1.0;
  double reward_goal = 1.0;
  // Goals are always terminal; holes are not unless this is set.
  bool holes_terminal = false;

  bool IsValid(std::string* error) const;
};

// The FrozenLake MDP of `map`: 4 actions (left, down, right, up), the grid
// layout attached, start state S with probability 1, goals (and holes if asked)
// terminal.
Mdp BuildFrozenLake(const LakeMap& map,
                    const FrozenLakeDynamics& dynamics = {});

// The pieces BuildFrozenLake is made of, for a builder of only some of the
// rows (the distributed engine: each process its own states).
// Whether a cell of this kind is terminal (no outcomes, value 0).
bool IsTerminalLakeCell(const FrozenLakeDynamics& dynamics, char cell);
// One outcome of an action: where it lands, how likely, what it pays.
struct LakeOutcome {
  int next_state = 0;
  double probability = 0.0;
  double reward = 0.0;
};
inline constexpr int kMaxLakeOutcomes = 3;
// Writes the outcomes of action `a` in state `s` to `outcomes` (room for
// kMaxLakeOutcomes), in the order the model stores them (the intended
// direction, then the two slips, those of probability 0 left out; a wall
// bump stays in the cell, so a row may name a state twice), and returns how
// many: none in a terminal cell.
int LakeOutcomes(const LakeMap& map, const FrozenLakeDynamics& dynamics, int s,
                 int a, LakeOutcome* outcomes);
// How the lake draws: its four kinds of cell and an arrow per action.
GridLayout LakeGridLayout(const LakeMap& map);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_FROZEN_LAKE_H_
