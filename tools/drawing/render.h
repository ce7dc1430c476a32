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

// The policy as arrows (or "< v > ^" with `ascii`), each cell prefixed by its
// mark: 'S' start, 'H' hole, ' ' frozen; goals and other terminal cells show
// their letter alone, as no action is taken there.
std::string RenderPolicyGrid(const Mdp& mdp, const DeterministicPolicy& policy,
                             bool ascii);

// For MDPs without a grid: one line per shown state (Mdp::num_shown_states)
// with its name, value (4 decimals, or an exponent as above) and action.
std::string RenderValueTable(const Mdp& mdp, std::span<const double> values,
                             const DeterministicPolicy& policy);

// The arrow of a lake action (0 left, 1 down, 2 right, 3 up).
const char* ActionArrow(int action, bool ascii);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_DRAWING_RENDER_H_
