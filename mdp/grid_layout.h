#ifndef BELLMAN_MDP_GRID_LAYOUT_H_
#define BELLMAN_MDP_GRID_LAYOUT_H_

#include <string>
#include <vector>

namespace bellman {

// How a grid world is drawn, declared by the world itself (the lake's in
// worlds/frozen_lake.cc): which kind of cell each state is, what each kind
// means and looks like, and which way each action points. Pictures, their
// keys and the text grids read only this, so a world with other cells or
// other actions draws without code elsewhere. Every member has an
// initializer, so that a world names only the ones it sets.

// A colour with components in [0, 1].
struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;

  bool operator==(const Rgb&) const = default;
};

// The shape that marks a kind's cells in pictures, in the cell's top-left
// corner (where arrows and numbers leave room) or, for kBorder, along its
// edge. Marks show a kind on cells coloured by values, where fills cannot.
enum class CellMark {
  kNone,
  kDot,     // a disc (the lake's holes)
  kFlag,    // a corner triangle (the lake's start)
  kBorder,  // a square inside the edge (the lake's goals)
  kCross,   // an X
};

struct CellKind {
  // Its character in GridLayout::cells and in text grids: printable ASCII.
  char symbol = '?';
  // One word (letters, digits, '-', '_'): the key of text grids ("S start"),
  // and the class of its marks in SVG pictures (<circle class="hole">).
  std::string name = {};
  // Its entry in a picture's key; empty: its name.
  std::string legend = {};
  // Its cells' colour on a map drawn without values.
  Rgb fill = {};
  CellMark mark = CellMark::kNone;
  // Cells that must stay visible at every size (the lake's holes): on cells
  // coloured by values too small for marks to read, and in heat maps, they
  // are filled with a colour the values' palette does not use, and the key
  // says so. At most one kind is, as the palettes leave one such colour.
  bool always_visible = false;
  // A cell the agent is meant to reach (the lake's goals): a command warns
  // when no such cell can be reached from the start. A layout without goal
  // kinds counts its terminal states as the goals.
  bool goal = false;
};

// How one action is drawn.
struct ActionArrow {
  // In text grids: one character of one column ("←", "↘", "·"), in UTF-8.
  std::string glyph = {};
  // The same with --ascii: printable ASCII ('<').
  char ascii = '?';
  // Where it points in pictures, x to the right and y down: the column and
  // row steps of the move it intends; (0, 0) for an action that stays put,
  // drawn as a dot.
  double dx = 0.0;
  double dy = 0.0;
};

// The drawing of a grid world: state = row * cols + col, row 0 at the top.
// Mdp holds only valid layouts (MdpBuilder::Build checks IsValid).
struct GridLayout {
  int rows = 0;
  int cols = 0;
  std::vector<char> cells = {};  // rows * cols kind symbols, row-major
  // Every kind of cell, each symbol once. The first is the ground, the
  // ordinary cell most of the map is (the lake's frozen F): without a mark,
  // not always visible, left out of the keys, blank before its arrows in text
  // grids, and the backdrop of the key's icons on pictures of values.
  std::vector<CellKind> kinds = {};
  std::vector<ActionArrow> arrows = {};  // one per action

  char cell(int row, int col) const { return cells[row * cols + col]; }
  char cell_of_state(int state) const { return cells[state]; }
  const CellKind& ground() const { return kinds.front(); }
  const CellKind& kind_of_state(int state) const;

  // False, with the first problem in `error`, unless the layout covers
  // `num_states` states, its kinds are as described above, every cell is one
  // of them, and it has an arrow for each of `num_actions` actions.
  bool IsValid(int num_states, int num_actions, std::string* error) const;
};

}  // namespace bellman

#endif  // BELLMAN_MDP_GRID_LAYOUT_H_
