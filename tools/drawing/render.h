#ifndef BELLMAN_TOOLS_DRAWING_RENDER_H_
#define BELLMAN_TOOLS_DRAWING_RENDER_H_

#include <span>
#include <string>

#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Grids larger than this many columns are not drawn as text (JSON has every
// value).
inline constexpr int kMaxDrawnColumns = 40;

// Fixed decimals read best, but a value of 1e300 in them is 300 digits: a
// table or grid with any |value| of 1e6 or more writes every value with an
// exponent, so that its columns stay aligned.
bool NeedsExponents(std::span<const double> values);

// Values as a grid with 3 decimals, one row of the map per line; with an
// exponent (2 decimals) when some |value| is 1e6 or more.
std::string RenderValueGrid(const GridLayout& grid,
                            std::span<const double> values);

// The policy as the grid's arrows (their ASCII forms with `ascii`), each cell
// prefixed by its kind's symbol, blank for the ground (on the lake "S←", " ↓",
// "H→"); terminal cells show their symbol alone, as no action is taken there.
std::string RenderPolicyGrid(const Mdp& mdp, const DeterministicPolicy& policy,
                             bool ascii);

// What a command writes in place of a grid too wide to draw as text:
// "(a 64x64 grid is too large to draw as text; --format json gives
// <json_gives>)" and a blank line.
std::string TooWideToDrawNote(const GridLayout& grid,
                              const std::string& json_gives);

// What the symbols of a policy grid mean, every kind but the ground: "S start,
// H hole, G goal" on the lake.
std::string PolicyGridKey(const GridLayout& grid);

// For MDPs without a grid: one line per shown state (Mdp::num_shown_states)
// with its name, value (4 decimals, or an exponent as above) and action.
std::string RenderValueTable(const Mdp& mdp, std::span<const double> values,
                             const DeterministicPolicy& policy);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_RENDER_H_
