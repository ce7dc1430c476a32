#include "bellman/tools/drawing/render.h"

#include <algorithm>
#include <cmath>

#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {
constexpr double kLargestFixedValue = 1e6;
}  // namespace

bool NeedsExponents(std::span<const double> values) {
  return std::any_of(values.begin(), values.end(), [](double v) {
    return std::abs(v) >= kLargestFixedValue;
  });
}

std::string RenderValueGrid(const GridLayout& grid,
                            std::span<const double> values) {
  const char* format = NeedsExponents(values) ? "%9.2e" : "%6.3f";
  std::string text;
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      if (col > 0) text += ' ';
      text += internal::StrFormat(format, values[row * grid.cols + col]);
    }
    text += '\n';
  }
  return text;
}

std::string RenderPolicyGrid(const Mdp& mdp, const DeterministicPolicy& policy,
                             bool ascii) {
  const GridLayout& grid = *mdp.grid();
  const char ground = grid.ground().symbol;
  std::string text;
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      const int s = row * grid.cols + col;
      const char symbol = grid.cell_of_state(s);
      if (col > 0) text += "  ";
      if (mdp.is_terminal(s)) {
        text += symbol;
        text += ' ';
        continue;
      }
      text += symbol == ground ? ' ' : symbol;
      // One arrow per action: the builder checked the layout, the caller
      // the policy.
      const ActionArrow& arrow = grid.arrows[policy[s]];
      if (ascii) {
        text += arrow.ascii;
      } else {
        text += arrow.glyph;
      }
    }
    text += '\n';
  }
  return text;
}

std::string TooWideToDrawNote(const GridLayout& grid,
                              const std::string& json_gives) {
  return internal::StrFormat(
      "(a %dx%d grid is too large to draw as text; --format json gives %s)\n\n",
      grid.rows, grid.cols, json_gives.c_str());
}

std::string PolicyGridKey(const GridLayout& grid) {
  std::string key;
  for (const CellKind& kind : std::span(grid.kinds).subspan(1)) {
    if (!key.empty()) key += ", ";
    key += kind.symbol;
    key += ' ';
    key += kind.name;
  }
  return key;
}

std::string RenderValueTable(const Mdp& mdp, std::span<const double> values,
                             const DeterministicPolicy& policy) {
  size_t width = 5;
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    width = std::max(width, mdp.state_name(s).size());
  }
  const char* format =
      NeedsExponents(values) ? "%-*s  %10.3e  %s\n" : "%-*s  %10.4f  %s\n";
  std::string text = internal::StrFormat(
      "%-*s  %10s  %s\n", static_cast<int>(width), "state", "value", "action");
  for (int s = 0; s < mdp.num_shown_states(); ++s) {
    text += internal::StrFormat(
        format, static_cast<int>(width), mdp.state_name(s).c_str(), values[s],
        mdp.is_terminal(s) ? "(terminal)" : mdp.action_name(policy[s]).c_str());
  }
  return text;
}

}  // namespace bellman
