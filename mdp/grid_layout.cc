#include "bellman/mdp/grid_layout.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>

#include "bellman/mdp/base/strings.h"

namespace bellman {
namespace {

bool IsPrintable(char c) { return c > ' ' && c <= '~'; }

// A character for a message: 'X', or its byte value when it does not print.
std::string Quoted(char c) {
  if (IsPrintable(c)) return internal::StrFormat("'%c'", c);
  return internal::StrFormat("byte 0x%02x", static_cast<unsigned char>(c));
}

bool IsWord(const std::string& text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) {
           return std::isalnum(c) || c == '-' || c == '_';
         });
}

bool IsOneCharacter(const std::string& utf8) {
  const auto starts = std::count_if(utf8.begin(), utf8.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  });
  return starts == 1 && utf8.find('\n') == std::string::npos;
}

bool InUnitRange(double v) { return v >= 0.0 && v <= 1.0; }

bool KindsAreValid(const std::vector<CellKind>& kinds, std::string* error) {
  if (kinds.empty()) {
    *error = "grid layout declares no cell kinds";
    return false;
  }
  std::array<bool, 256> seen{};
  const CellKind* always_visible = nullptr;
  for (const CellKind& kind : kinds) {
    const std::string symbol = Quoted(kind.symbol);
    if (!IsPrintable(kind.symbol)) {
      *error =
          "grid cell kind " + symbol + ": a symbol must be printable ASCII";
      return false;
    }
    bool& declared = seen[static_cast<unsigned char>(kind.symbol)];
    if (declared) {
      *error = "grid cell kind " + symbol + " is declared twice";
      return false;
    }
    declared = true;
    if (!IsWord(kind.name)) {
      *error = internal::StrFormat(
          "grid cell kind %s: its name must be one word of letters, digits, "
          "'-' or '_', got '%s'",
          symbol.c_str(), kind.name.c_str());
      return false;
    }
    if (!InUnitRange(kind.fill.r) || !InUnitRange(kind.fill.g) ||
        !InUnitRange(kind.fill.b)) {
      *error = "grid cell kind " + symbol +
               ": its fill's components must be in [0, 1]";
      return false;
    }
    if (static_cast<int>(kind.mark) < static_cast<int>(CellMark::kNone) ||
        static_cast<int>(kind.mark) > static_cast<int>(CellMark::kCross)) {
      *error = internal::StrFormat(
          "grid cell kind %s: mark %d is none of CellMark's", symbol.c_str(),
          static_cast<int>(kind.mark));
      return false;
    }
    if (&kind == &kinds.front() &&
        (kind.mark != CellMark::kNone || kind.always_visible)) {
      *error = "grid cell kind " + symbol +
               " is the ground (the first kind): it has no mark and is not "
               "always visible";
      return false;
    }
    if (kind.always_visible && always_visible != nullptr) {
      *error = internal::StrFormat(
          "grid cell kinds %s and %s are both always visible; at most one "
          "can be, as the value palettes leave one colour free",
          Quoted(always_visible->symbol).c_str(), symbol.c_str());
      return false;
    }
    if (kind.always_visible) always_visible = &kind;
  }
  return true;
}

bool ArrowsAreValid(const std::vector<ActionArrow>& arrows, int num_actions,
                    std::string* error) {
  if (arrows.size() != static_cast<size_t>(num_actions)) {
    *error = internal::StrFormat("%zu action arrows for %d actions",
                                 arrows.size(), num_actions);
    return false;
  }
  for (size_t a = 0; a < arrows.size(); ++a) {
    const ActionArrow& arrow = arrows[a];
    if (!IsOneCharacter(arrow.glyph)) {
      *error = internal::StrFormat(
          "action %zu: its arrow glyph must be one character, "
          "got '%s'",
          a, arrow.glyph.c_str());
      return false;
    }
    if (!IsPrintable(arrow.ascii)) {
      *error = internal::StrFormat(
          "action %zu: its ASCII arrow must be printable, got %s", a,
          Quoted(arrow.ascii).c_str());
      return false;
    }
    if (!std::isfinite(arrow.dx) || !std::isfinite(arrow.dy)) {
      *error = internal::StrFormat(
          "action %zu: its arrow's direction must be finite", a);
      return false;
    }
  }
  return true;
}

}  // namespace

const CellKind& GridLayout::kind_of_state(int state) const {
  const char symbol = cells[state];
  // A handful of kinds: a scan beats any index.
  return *std::find_if(kinds.begin(), kinds.end(), [symbol](const CellKind& k) {
    return k.symbol == symbol;
  });
}

bool GridLayout::IsValid(int num_states, int num_actions,
                         std::string* error) const {
  if (rows <= 0 || cols <= 0 ||
      static_cast<int64_t>(rows) * cols != num_states ||
      static_cast<int64_t>(cells.size()) != num_states) {
    *error = internal::StrFormat("grid layout %dx%d does not match %d states",
                                 rows, cols, num_states);
    return false;
  }
  if (!KindsAreValid(kinds, error)) return false;
  std::array<bool, 256> declared{};
  for (const CellKind& kind : kinds) {
    declared[static_cast<unsigned char>(kind.symbol)] = true;
  }
  for (int s = 0; s < num_states; ++s) {
    if (!declared[static_cast<unsigned char>(cells[s])]) {
      *error = internal::StrFormat(
          "grid cell (%d,%d) is %s, which is none of the "
          "layout's cell kinds",
          s / cols, s % cols, Quoted(cells[s]).c_str());
      return false;
    }
  }
  return ArrowsAreValid(arrows, num_actions, error);
}

}  // namespace bellman
