#include "bellman/tools/drawing/grid_picture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/drawing/canvas.h"
#include "bellman/tools/drawing/colors.h"

namespace bellman {
namespace {

using internal::Canvas;
using internal::kInk;
using internal::kMargin;
using internal::kPaper;
using internal::kTitleHeight;
using internal::Point;
using internal::TextAnchor;
using internal::TextWidth;

constexpr Rgb kBlack{0.0, 0.0, 0.0};
constexpr Rgb kWhite{1.0, 1.0, 1.0};

// Black on light cells, white on dark ones (relative luminance of sRGB
// components, threshold near the middle of viridis).
Rgb ContrastColor(Rgb fill) {
  const double luminance = 0.2126 * fill.r + 0.7152 * fill.g + 0.0722 * fill.b;
  return luminance > 0.45 ? kBlack : kWhite;
}

// The always-visible kind in small cells coloured by values, in a colour the
// palette does not use: black below viridis' darkest #440154, and for RdBu,
// whose ends (#67001f, #053061) are near black, a mid grey without hue.
constexpr Rgb kSequentialOffPalette{0.0, 0.0, 0.0};
constexpr Rgb kSignedOffPalette{0.5, 0.5, 0.5};

// Sizes in pixels. Cells are as large as fits a grid of about kGridPixels,
// within [1, kMaxCellPixels]; a grid of more than kGridPixels cells a side gets
// one pixel per cell.
constexpr double kGridPixels = 576.0;
constexpr double kMaxCellPixels = 72.0;
constexpr double kLegendWidth = 96.0;
constexpr double kLegendBarWidth = 16.0;
constexpr double kMinLegendHeight = 160.0;
constexpr double kKeyRowHeight = 32.0;
constexpr double kKeyIcon = 20.0;
// Below these cell sizes the element does not fit and is left out.
constexpr double kMinArrowCellPixels = 10.0;
constexpr double kMinLetterCellPixels = 24.0;
constexpr double kMinNumberCellPixels = 44.0;
constexpr double kMinFramePixels = 8.0;

// Okabe and Ito's colour-blind-safe vermillion, for what differs.
constexpr Rgb kVermillion{0.835, 0.369, 0.0};

// One entry of the key under a grid: an icon drawn in a kKeyIcon square, and
// its meaning.
struct KeyEntry {
  std::function<void(double x, double y, Canvas&)> icon;
  std::string text;
};

// Width of a key entry: the icon, a gap, and the text in 11 px.
double KeyEntryWidth(const KeyEntry& entry) {
  return kKeyIcon + 4.0 + TextWidth(entry.text, 11.0, false) + 14.0;
}

int KeyRows(std::span<const KeyEntry> entries, double width) {
  int rows = entries.empty() ? 0 : 1;
  double x = 0.0;
  for (const KeyEntry& entry : entries) {
    if (x > 0.0 && x + KeyEntryWidth(entry) > width) {
      ++rows;
      x = 0.0;
    }
    x += KeyEntryWidth(entry);
  }
  return rows;
}

void DrawKey(std::span<const KeyEntry> entries, double left, double top,
             double width, Canvas& canvas) {
  double x = 0.0;
  double y = top + 6.0;
  for (const KeyEntry& entry : entries) {
    if (x > 0.0 && x + KeyEntryWidth(entry) > width) {
      x = 0.0;
      y += kKeyRowHeight;
    }
    entry.icon(left + x, y, canvas);
    canvas.Text({left + x + kKeyIcon + 4.0, y + 14.0}, entry.text, 11.0, kInk,
                TextAnchor::kStart, false);
    x += KeyEntryWidth(entry);
  }
}

struct Layout {
  double cell = 0.0;
  double grid_x = 0.0;
  double grid_y = 0.0;
  double key_width = 0.0;  // the key's rows wrap at this width
  int width = 0;
  int height = 0;
};

// The side of a cell: as large as fits a grid of about kGridPixels.
double LayOutCell(const GridLayout& grid) {
  return std::clamp(std::floor(kGridPixels / std::max(grid.rows, grid.cols)),
                    1.0, kMaxCellPixels);
}

Layout LayOut(const GridLayout& grid, const std::string& title, bool has_legend,
              std::span<const KeyEntry> key) {
  const bool has_title = !title.empty();
  Layout layout;
  layout.cell = LayOutCell(grid);
  layout.grid_x = kMargin;
  layout.grid_y = kMargin + (has_title ? kTitleHeight : 0.0);
  const double grid_width = grid.cols * layout.cell;
  const double grid_height = grid.rows * layout.cell;
  const double legend = has_legend ? kLegendWidth : 0.0;
  // As wide as the title too (15 px bold), which small grids would cut off.
  layout.width = static_cast<int>(
      std::ceil(2 * kMargin +
                std::max(grid_width + legend, TextWidth(title, 15.0, true))));
  // The legend reaches below a grid shorter than it (a corridor): the key
  // under the grid then keeps to the grid's width, clear of the legend.
  layout.key_width = has_legend && grid_height < kMinLegendHeight
                         ? grid_width
                         : layout.width - 2 * kMargin;
  const double key_height = kKeyRowHeight * KeyRows(key, layout.key_width);
  const double body =
      std::max(grid_height + key_height, has_legend ? kMinLegendHeight : 0.0);
  layout.height = static_cast<int>(std::ceil(layout.grid_y + body + kMargin));
  return layout;
}

// The arrow of `arrow` through `centre`, `length` long, along its direction
// whatever its length; an action that stays put is a dot.
void DrawArrow(const ActionArrow& arrow, Point centre, double length, Rgb color,
               Canvas& canvas) {
  const double norm = std::hypot(arrow.dx, arrow.dy);
  if (norm == 0.0) {
    canvas.Disc(centre, 0.2 * length, color, "arrow");
    return;
  }
  const Point d{arrow.dx / norm, arrow.dy / norm};
  const double half = length / 2.0;
  const double shaft = length * 0.14;
  const double head = length * 0.42;
  const double head_half_width = length * 0.3;
  // The arrow pointing right, then rotated.
  const std::array<Point, 7> right = {{{-half, -shaft / 2},
                                       {half - head, -shaft / 2},
                                       {half - head, -head_half_width},
                                       {half, 0.0},
                                       {half - head, head_half_width},
                                       {half - head, shaft / 2},
                                       {-half, shaft / 2}}};
  std::array<Point, 7> shape;
  for (size_t i = 0; i < right.size(); ++i) {
    shape[i] = {centre.x + right[i].x * d.x - right[i].y * d.y,
                centre.y + right[i].x * d.y + right[i].y * d.x};
  }
  canvas.Polygon(shape, color, "arrow");
}

// Values to colours: viridis over [low, high], or RdBu over [low, high] =
// [-m, m], where t = 0.5 is 0.
struct ColorScale {
  double low = 0.0;
  double high = 1.0;
  bool diverging = false;

  Rgb ColorAt(double t) const {
    return diverging ? DivergingColor(t) : ViridisColor(t);
  }
  Rgb ColorOf(double value) const {
    return ColorAt((value - low) / (high - low));
  }
  Rgb OffPalette() const {
    return diverging ? kSignedOffPalette : kSequentialOffPalette;
  }
};

ColorScale FitColorScale(std::span<const double> values, ValueScale scale) {
  if (scale == ValueScale::kSigned) {
    double largest = 0.0;
    for (const double value : values) {
      largest = std::max(largest, std::abs(value));
    }
    // All zero: any symmetric range puts them in the middle.
    if (!(largest > 0.0)) largest = 1.0;
    return {-largest, largest, true};
  }
  const auto [min, max] = std::minmax_element(values.begin(), values.end());
  if (*max > *min) return {*min, *max, false};
  // One value: in the middle of a bar whose labels differ.
  const double half = std::max(0.5, 0.5 * std::abs(*min));
  return {*min - half, *min + half, false};
}

// The colour bar beside the grid: its label on top, five ticks from the low
// end to the high one (the middle one is 0 on a signed scale).
void DrawLegend(const Layout& layout, const GridLayout& grid,
                const std::string& label, const ColorScale& scale,
                Canvas& canvas) {
  const double x = layout.grid_x + grid.cols * layout.cell + 20.0;
  const double top = layout.grid_y + 14.0;
  const double height =
      std::max(grid.rows * layout.cell, kMinLegendHeight) - 14.0;
  canvas.Text({x, top - 11.0}, label, 12.0, kInk, TextAnchor::kStart, true);
  constexpr int kStrips = 64;
  for (int k = 0; k < kStrips; ++k) {
    const double t = 1.0 - (k + 0.5) / kStrips;
    canvas.Rect(x, top + height * k / kStrips, kLegendBarWidth,
                height / kStrips + 0.5, scale.ColorAt(t));
  }
  constexpr int kTicks = 5;
  for (int k = 0; k < kTicks; ++k) {
    const double t = static_cast<double>(k) / (kTicks - 1);
    const double y = top + height * (1.0 - t);
    const double value = k == kTicks / 2 && scale.diverging
                             ? 0.0
                             : scale.low + t * (scale.high - scale.low);
    canvas.Rect(x + kLegendBarWidth, y - 0.5, 4.0, 1.0, kInk);
    canvas.Text({x + kLegendBarWidth + 6.0, y + 4.0},
                internal::StrFormat("%.3g", value), 11.0, kInk,
                TextAnchor::kStart, false);
  }
}

// An X of two bars `width` wide, corner to corner of the square of `side`
// from (x, y).
std::array<Point, 12> CrossShape(double x, double y, double side,
                                 double width) {
  const double c = side / 2;     // the centre, from (x, y)
  const double w = width / 2;    // half a bar, across it
  const double l = c * M_SQRT2;  // half a bar, along it
  // A plus of arms l long, then turned by 45 degrees.
  const std::array<Point, 12> plus = {{{w, -w},
                                       {w, -l},
                                       {-w, -l},
                                       {-w, -w},
                                       {-l, -w},
                                       {-l, w},
                                       {-w, w},
                                       {-w, l},
                                       {w, l},
                                       {w, w},
                                       {l, w},
                                       {l, -w}}};
  std::array<Point, 12> shape;
  for (size_t i = 0; i < plus.size(); ++i) {
    shape[i] = {x + c + (plus[i].x - plus[i].y) * M_SQRT1_2,
                y + c + (plus[i].x + plus[i].y) * M_SQRT1_2};
  }
  return shape;
}

// Marks sit in the cell's top-left corner, which arrows and numbers leave
// free (a border runs along the edge); terminal cells (no arrow) get their
// kind's symbol in the middle where it fits.
void DrawMark(const CellKind& kind, bool terminal, double x, double y,
              double cell, Rgb mark, Canvas& canvas) {
  switch (kind.mark) {
    case CellMark::kNone:
      break;
    case CellMark::kDot:
      canvas.Disc({x + 0.16 * cell, y + 0.16 * cell}, 0.1 * cell, mark,
                  kind.name);
      break;
    case CellMark::kFlag: {
      const std::array<Point, 3> flag = {
          {{x, y}, {x + 0.3 * cell, y}, {x, y + 0.3 * cell}}};
      canvas.Polygon(flag, mark, kind.name);
      break;
    }
    case CellMark::kBorder: {
      const double inset = 0.1 * cell;
      canvas.Frame(x + inset, y + inset, cell - 2 * inset, cell - 2 * inset,
                   std::max(1.0, 0.06 * cell), mark, kind.name);
      break;
    }
    case CellMark::kCross:
      canvas.Polygon(CrossShape(x + 0.06 * cell, y + 0.06 * cell, 0.2 * cell,
                                std::max(1.0, 0.06 * cell)),
                     mark, kind.name);
      break;
  }
  if (terminal && cell >= kMinLetterCellPixels) {
    canvas.Text({x + cell / 2, y + 0.6 * cell}, std::string(1, kind.symbol),
                0.3 * cell, mark, TextAnchor::kMiddle, true);
  }
}

// Whether the always-visible kind is filled with its scale's off-palette
// colour rather than its value's.
bool AlwaysVisibleFilled(bool has_values, double cell) {
  return has_values && cell < kMinVisibleMarkCellPixels;
}

// The key entries of the cell kinds the grid shows, in cells of `cell`
// pixels: vector cells carry marks; the heat map shows only colours. A kind
// is listed where it can be told from the ground: by its mark, by its fill on
// the map alone, or by the off-palette fill of the always-visible kind.
std::vector<KeyEntry> MarkKey(const GridLayout& grid, bool has_values,
                              double cell, Rgb off_palette) {
  const bool marked = cell >= kMinVectorCellPixels;
  const auto entry = [marked](const CellKind& kind, Rgb fill,
                              std::string text) {
    return KeyEntry{[&kind, fill, marked](double x, double y, Canvas& canvas) {
                      canvas.Rect(x, y, kKeyIcon, kKeyIcon, fill);
                      if (marked) {
                        DrawMark(kind, false, x, y, kKeyIcon,
                                 ContrastColor(fill), canvas);
                      }
                    },
                    std::move(text)};
  };
  const Rgb ground = grid.ground().fill;
  std::vector<KeyEntry> key;
  for (const CellKind& kind : std::span(grid.kinds).subspan(1)) {
    if (kind.always_visible && AlwaysVisibleFilled(has_values, cell)) {
      key.push_back(
          entry(kind, off_palette, kind.name + " (its value not shown)"));
      continue;
    }
    const bool own_fill = !has_values && kind.fill != ground;
    if ((marked && kind.mark != CellMark::kNone) || own_fill) {
      // Each icon on its cell's fill: the kind's colour on the map alone;
      // with values, the ground's.
      key.push_back(entry(kind, has_values ? ground : kind.fill,
                          kind.legend.empty() ? kind.name : kind.legend));
    }
  }
  return key;
}

// What a cell shows beyond its fill and marks, given its position and the
// colour that contrasts with its fill.
using CellContent = std::function<void(int s, double x, double y, double cell,
                                       Rgb mark, Canvas& canvas)>;

// The picture every grid shares: title, cells filled by `fill_of`, marks,
// `content` per cell, grid lines, and the key; cells too small for vector
// shapes become one raster image without marks, over which `content` draws
// only for `overlaid_states` (what stays visible at any size, such as
// frames), so that a million cells cost no million calls.
void DrawGrid(const Mdp& mdp, const Layout& layout, const std::string& title,
              const std::function<Rgb(int)>& fill_of,
              const CellContent& content, std::span<const int> overlaid_states,
              std::span<const KeyEntry> key, Canvas& canvas) {
  const GridLayout& grid = *mdp.grid();
  canvas.Rect(0, 0, layout.width, layout.height, kPaper);
  internal::DrawTitle(title, canvas);
  const int num_cells = grid.rows * grid.cols;
  const double cell = layout.cell;
  if (cell < kMinVectorCellPixels) {
    std::vector<Rgb> colors(num_cells);
    for (int s = 0; s < num_cells; ++s) colors[s] = fill_of(s);
    canvas.Raster(layout.grid_x, layout.grid_y, grid.cols, grid.rows, cell,
                  colors);
    for (const int s : overlaid_states) {
      content(s, layout.grid_x + (s % grid.cols) * cell,
              layout.grid_y + (s / grid.cols) * cell, cell,
              ContrastColor(colors[s]), canvas);
    }
  } else {
    for (int s = 0; s < num_cells; ++s) {
      const double x = layout.grid_x + (s % grid.cols) * cell;
      const double y = layout.grid_y + (s / grid.cols) * cell;
      const Rgb fill = fill_of(s);
      const Rgb mark = ContrastColor(fill);
      canvas.Cell(s, x, y, cell, fill);
      DrawMark(grid.kind_of_state(s), mdp.is_terminal(s), x, y, cell, mark,
               canvas);
      content(s, x, y, cell, mark, canvas);
    }
  }
  if (cell >= 12.0) {
    for (int row = 1; row < grid.rows; ++row) {
      canvas.Rect(layout.grid_x, layout.grid_y + row * cell - 0.5,
                  grid.cols * cell, 1.0, kPaper);
    }
    for (int col = 1; col < grid.cols; ++col) {
      canvas.Rect(layout.grid_x + col * cell - 0.5, layout.grid_y, 1.0,
                  grid.rows * cell, kPaper);
    }
  }
  DrawKey(key, layout.grid_x, layout.grid_y + grid.rows * cell,
          layout.key_width, canvas);
}

void CheckGrid(const Mdp& mdp) {
  if (!mdp.grid()) {
    throw InvalidInput(
        "this model has no grid to draw (only grid worlds have pictures; "
        "--format text or json lists every state)");
  }
}

// One flag per state, set for `states`; `what` names them in the error for
// one that is not a state.
std::vector<uint8_t> StateFlags(const Mdp& mdp, std::span<const int> states,
                                const char* what) {
  std::vector<uint8_t> flags(mdp.num_states(), 0);
  for (const int s : states) {
    if (s < 0 || s >= mdp.num_states()) {
      throw InvalidInput(internal::StrFormat("%s state %d is not in 0..%d",
                                             what, s, mdp.num_states() - 1));
    }
    flags[s] = 1;
  }
  return flags;
}

// A key icon: a frame of `color` around a ground cell.
KeyEntry FrameKey(const GridLayout& grid, Rgb color, const std::string& text) {
  return {
      [color, ground = grid.ground().fill](double x, double y, Canvas& canvas) {
        canvas.Rect(x, y, kKeyIcon, kKeyIcon, ground);
        canvas.Frame(x, y, kKeyIcon, kKeyIcon, 2.0, color);
      },
      text};
}

double FrameWidth(double cell) { return std::max(1.0, 0.07 * cell); }

void CheckArrows(const Mdp& mdp, const DeterministicPolicy& policy) {
  if (policy.size() != static_cast<size_t>(mdp.num_states())) {
    throw InvalidInput(
        internal::StrFormat("a policy of %zu actions for %d states",
                            policy.size(), mdp.num_states()));
  }
  const int num_arrows = static_cast<int>(mdp.grid()->arrows.size());
  for (const int action : policy) {
    if (action < 0 || action >= num_arrows) {
      throw InvalidInput(internal::StrFormat(
          "action %d has no arrow: this grid draws actions 0 to %d", action,
          num_arrows - 1));
    }
  }
}

}  // namespace

std::string DrawGridPicture(const Mdp& mdp, const GridPicture& picture,
                            PictureFormat format) {
  CheckGrid(mdp);
  if (!picture.values.empty() &&
      picture.values.size() != static_cast<size_t>(mdp.num_states())) {
    throw InvalidInput(internal::StrFormat("%zu values for a grid of %d states",
                                           picture.values.size(),
                                           mdp.num_states()));
  }
  if (picture.policy != nullptr) CheckArrows(mdp, *picture.policy);
  const std::vector<uint8_t> framed =
      StateFlags(mdp, picture.framed_states, "framed");
  const bool has_values = !picture.values.empty();
  const ColorScale scale =
      has_values ? FitColorScale(picture.values, picture.scale) : ColorScale{};
  const GridLayout& grid = *mdp.grid();
  std::vector<KeyEntry> key =
      MarkKey(grid, has_values, LayOutCell(grid), scale.OffPalette());
  if (!picture.framed_label.empty()) {
    key.push_back(FrameKey(grid, kVermillion, picture.framed_label));
  }
  const Layout layout = LayOut(grid, picture.title, has_values, key);
  const bool filled = AlwaysVisibleFilled(has_values, layout.cell);
  const auto fill_of = [&](int s) {
    const CellKind& kind = grid.kind_of_state(s);
    if (!has_values) return kind.fill;
    if (filled && kind.always_visible) return scale.OffPalette();
    return scale.ColorOf(picture.values[s]);
  };
  const auto content = [&](int s, double x, double y, double cell, Rgb mark,
                           Canvas& canvas) {
    // A terminal cell's value is 0 by definition; its symbol says so.
    const bool number = picture.numbers && has_values && !mdp.is_terminal(s) &&
                        cell >= kMinNumberCellPixels;
    if (picture.policy != nullptr && !mdp.is_terminal(s) &&
        cell >= kMinArrowCellPixels) {
      const Point centre{x + cell / 2, y + cell * (number ? 0.42 : 0.5)};
      DrawArrow(grid.arrows[(*picture.policy)[s]], centre, 0.56 * cell, mark,
                canvas);
    }
    if (number) {
      canvas.Text({x + cell / 2, y + 0.9 * cell},
                  internal::StrFormat("%.3f", picture.values[s]), 0.17 * cell,
                  mark, TextAnchor::kMiddle, false);
    }
    if (framed[s]) {
      // Centred on its cell and never smaller than kMinFramePixels, so that
      // it stays visible on cells of a few pixels.
      const double side = std::max(cell, kMinFramePixels);
      const double inset = (cell - side) / 2;
      canvas.Frame(x + inset, y + inset, side, side, FrameWidth(side),
                   kVermillion, "framed");
    }
  };
  return internal::DrawPicture(
      layout.width, layout.height, format, [&](Canvas& canvas) {
        DrawGrid(mdp, layout, picture.title, fill_of, content,
                 picture.framed_states, key, canvas);
        if (has_values) {
          DrawLegend(layout, grid, picture.value_label, scale, canvas);
        }
      });
}

}  // namespace bellman
