#include "bellman/tools/drawing/picture.h"

#include <cairo.h>

#include <algorithm>
#include <array>
#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {
namespace {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

enum class TextAnchor { kStart, kMiddle, kEnd };

// What the drawing routine needs of a surface. Calls are per cell at most, and
// large grids go through Raster, so a virtual call here costs nothing that
// matters.
class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void Rect(double x, double y, double width, double height,
                    Rgb fill) = 0;
  // A grid cell: a rectangle that the SVG marks with its state.
  virtual void Cell(int state, double x, double y, double size, Rgb fill) = 0;
  // `role` names the shape for scripts reading the SVG ("arrow", "hole"), or
  // is empty.
  virtual void Polygon(std::span<const Point> points, Rgb fill,
                       std::string_view role = {}) = 0;
  virtual void Disc(Point centre, double radius, Rgb fill,
                    std::string_view role = {}) = 0;
  // An open line through `points`.
  virtual void Polyline(std::span<const Point> points, Rgb color, double width,
                        std::string_view role = {}) = 0;
  // The outline of a rectangle, `width` wide, inside its bounds.
  virtual void Frame(double x, double y, double width, double height,
                     double line, Rgb color, std::string_view role = {}) = 0;
  virtual void Text(Point at, const std::string& text, double size, Rgb color,
                    TextAnchor anchor, bool bold) = 0;
  // `colors` holds rows * cols cells, row-major, each drawn as a square of
  // `cell` pixels from (x, y).
  virtual void Raster(double x, double y, int cols, int rows, double cell,
                      std::span<const Rgb> colors) = 0;
};

uint32_t OpaquePixel(Rgb color) {
  const auto channel = [](double v) {
    return static_cast<uint32_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
  };
  return 0xFF000000u | channel(color.r) << 16 | channel(color.g) << 8 |
         channel(color.b);
}

using SurfacePtr =
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;

// A cairo image of the cells, one pixel each, for scaling up with nearest
// neighbours.
SurfacePtr CellImage(int cols, int rows, std::span<const Rgb> colors) {
  SurfacePtr image(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, cols, rows),
                   &cairo_surface_destroy);
  cairo_surface_flush(image.get());
  unsigned char* data = cairo_image_surface_get_data(image.get());
  const int stride = cairo_image_surface_get_stride(image.get());
  for (int row = 0; row < rows; ++row) {
    auto* pixels = reinterpret_cast<uint32_t*>(data + row * stride);
    for (int col = 0; col < cols; ++col) {
      pixels[col] = OpaquePixel(colors[static_cast<size_t>(row) * cols + col]);
    }
  }
  cairo_surface_mark_dirty(image.get());
  return image;
}

cairo_status_t AppendToString(void* closure, const unsigned char* data,
                              unsigned int length) {
  static_cast<std::string*>(closure)->append(
      reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

std::string PngBytes(cairo_surface_t* surface) {
  std::string bytes;
  if (cairo_surface_write_to_png_stream(surface, &AppendToString, &bytes) !=
      CAIRO_STATUS_SUCCESS) {
    throw InvalidInput("cairo could not encode the PNG image");
  }
  return bytes;
}

class CairoCanvas final : public Canvas {
 public:
  CairoCanvas(int width, int height)
      : surface_(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height),
                 &cairo_surface_destroy),
        cairo_(cairo_create(surface_.get())) {
    if (cairo_surface_status(surface_.get()) != CAIRO_STATUS_SUCCESS) {
      throw InvalidInput(
          StrFormat("cairo could not make a %dx%d image", width, height));
    }
  }
  ~CairoCanvas() override { cairo_destroy(cairo_); }

  void Rect(double x, double y, double width, double height,
            Rgb fill) override {
    SetColor(fill);
    cairo_rectangle(cairo_, x, y, width, height);
    cairo_fill(cairo_);
  }
  void Cell(int, double x, double y, double size, Rgb fill) override {
    Rect(x, y, size, size, fill);
  }
  void Polygon(std::span<const Point> points, Rgb fill,
               std::string_view) override {
    SetColor(fill);
    cairo_move_to(cairo_, points[0].x, points[0].y);
    for (const Point& point : points.subspan(1)) {
      cairo_line_to(cairo_, point.x, point.y);
    }
    cairo_close_path(cairo_);
    cairo_fill(cairo_);
  }
  void Disc(Point centre, double radius, Rgb fill, std::string_view) override {
    SetColor(fill);
    cairo_new_sub_path(cairo_);
    cairo_arc(cairo_, centre.x, centre.y, radius, 0.0, 2.0 * M_PI);
    cairo_fill(cairo_);
  }
  void Polyline(std::span<const Point> points, Rgb color, double width,
                std::string_view) override {
    if (points.empty()) return;
    SetColor(color);
    cairo_set_line_width(cairo_, width);
    cairo_set_line_join(cairo_, CAIRO_LINE_JOIN_ROUND);
    cairo_move_to(cairo_, points[0].x, points[0].y);
    for (const Point& point : points.subspan(1)) {
      cairo_line_to(cairo_, point.x, point.y);
    }
    cairo_stroke(cairo_);
  }
  void Frame(double x, double y, double width, double height, double line,
             Rgb color, std::string_view) override {
    SetColor(color);
    cairo_set_line_width(cairo_, line);
    cairo_rectangle(cairo_, x + line / 2, y + line / 2, width - line,
                    height - line);
    cairo_stroke(cairo_);
  }
  void Text(Point at, const std::string& text, double size, Rgb color,
            TextAnchor anchor, bool bold) override {
    cairo_select_font_face(
        cairo_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
        bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cairo_, size);
    cairo_text_extents_t extents;
    cairo_text_extents(cairo_, text.c_str(), &extents);
    double x = at.x;
    if (anchor == TextAnchor::kMiddle) x -= extents.x_advance / 2.0;
    if (anchor == TextAnchor::kEnd) x -= extents.x_advance;
    SetColor(color);
    cairo_move_to(cairo_, x, at.y);
    cairo_show_text(cairo_, text.c_str());
  }
  void Raster(double x, double y, int cols, int rows, double cell,
              std::span<const Rgb> colors) override {
    const SurfacePtr image = CellImage(cols, rows, colors);
    cairo_save(cairo_);
    cairo_translate(cairo_, x, y);
    cairo_scale(cairo_, cell, cell);
    cairo_set_source_surface(cairo_, image.get(), 0.0, 0.0);
    cairo_pattern_set_filter(cairo_get_source(cairo_), CAIRO_FILTER_NEAREST);
    cairo_rectangle(cairo_, 0.0, 0.0, cols, rows);
    cairo_fill(cairo_);
    cairo_restore(cairo_);
  }

  std::string Png() {
    cairo_surface_flush(surface_.get());
    return PngBytes(surface_.get());
  }

 private:
  void SetColor(Rgb color) {
    cairo_set_source_rgb(cairo_, color.r, color.g, color.b);
  }

  SurfacePtr surface_;
  cairo_t* cairo_;
};

std::string SvgColor(Rgb color) {
  return StrFormat("#%06x", OpaquePixel(color) & 0xFFFFFFu);
}

std::string Base64(const std::string& bytes) {
  using namespace boost::archive::iterators;
  using Encoder =
      base64_from_binary<transform_width<std::string::const_iterator, 6, 8>>;
  std::string encoded(Encoder(bytes.begin()), Encoder(bytes.end()));
  encoded.append((3 - bytes.size() % 3) % 3, '=');
  return encoded;
}

std::string RoleAttribute(std::string_view role) {
  return role.empty() ? "" : " class=\"" + std::string(role) + "\"";
}

class SvgCanvas final : public Canvas {
 public:
  SvgCanvas(int width, int height) {
    svg_ = StrFormat(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
        "viewBox=\"0 0 %d %d\" font-family=\"DejaVu Sans, sans-serif\">\n",
        width, height, width, height);
  }

  void Rect(double x, double y, double width, double height,
            Rgb fill) override {
    svg_ += StrFormat(
        "<rect x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" height=\"%.6g\" "
        "fill=\"%s\"/>\n",
        x, y, width, height, SvgColor(fill).c_str());
  }
  void Cell(int state, double x, double y, double size, Rgb fill) override {
    svg_ += StrFormat(
        "<rect class=\"cell\" data-state=\"%d\" x=\"%.6g\" y=\"%.6g\" "
        "width=\"%.6g\" height=\"%.6g\" fill=\"%s\"/>\n",
        state, x, y, size, size, SvgColor(fill).c_str());
  }
  void Polygon(std::span<const Point> points, Rgb fill,
               std::string_view role) override {
    svg_ += "<polygon" + RoleAttribute(role) + " points=\"";
    for (const Point& point : points) {
      svg_ += StrFormat("%.6g,%.6g ", point.x, point.y);
    }
    svg_ += StrFormat("\" fill=\"%s\"/>\n", SvgColor(fill).c_str());
  }
  void Disc(Point centre, double radius, Rgb fill,
            std::string_view role) override {
    svg_ += "<circle" + RoleAttribute(role);
    svg_ += StrFormat(" cx=\"%.6g\" cy=\"%.6g\" r=\"%.6g\" fill=\"%s\"/>\n",
                      centre.x, centre.y, radius, SvgColor(fill).c_str());
  }
  void Polyline(std::span<const Point> points, Rgb color, double width,
                std::string_view role) override {
    svg_ += "<polyline" + RoleAttribute(role) + " points=\"";
    for (const Point& point : points) {
      svg_ += StrFormat("%.6g,%.6g ", point.x, point.y);
    }
    svg_ += StrFormat(
        "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.6g\" "
        "stroke-linejoin=\"round\"/>\n",
        SvgColor(color).c_str(), width);
  }
  void Frame(double x, double y, double width, double height, double line,
             Rgb color, std::string_view role) override {
    svg_ += "<rect" + RoleAttribute(role);
    svg_ += StrFormat(
        " x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" height=\"%.6g\" "
        "fill=\"none\" stroke=\"%s\" stroke-width=\"%.6g\"/>\n",
        x + line / 2, y + line / 2, width - line, height - line,
        SvgColor(color).c_str(), line);
  }
  void Text(Point at, const std::string& text, double size, Rgb color,
            TextAnchor anchor, bool bold) override {
    static const char* const kAnchors[] = {"start", "middle", "end"};
    svg_ += StrFormat(
        "<text x=\"%.6g\" y=\"%.6g\" font-size=\"%.6g\" fill=\"%s\" "
        "text-anchor=\"%s\"%s>%s</text>\n",
        at.x, at.y, size, SvgColor(color).c_str(),
        kAnchors[static_cast<int>(anchor)], bold ? " font-weight=\"bold\"" : "",
        XmlEscaped(text).c_str());
  }
  void Raster(double x, double y, int cols, int rows, double cell,
              std::span<const Rgb> colors) override {
    const SurfacePtr image = CellImage(cols, rows, colors);
    svg_ += StrFormat(
        "<image class=\"cells\" x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" "
        "height=\"%.6g\" style=\"image-rendering:pixelated\" "
        "preserveAspectRatio=\"none\" href=\"data:image/png;base64,",
        x, y, cols * cell, rows * cell);
    svg_ += Base64(PngBytes(image.get()));
    svg_ += "\"/>\n";
  }

  std::string Svg() const { return svg_ + "</svg>\n"; }

 private:
  std::string svg_;
};

// The colour at t in [0, 1] (clamped; NaN as 0) of a map given by evenly
// spaced anchors (0xRRGGBB), interpolated linearly in sRGB.
Rgb InterpolatedColor(std::span<const uint32_t> anchors, double t) {
  const auto rgb = [](uint32_t hex) {
    return Rgb{(hex >> 16 & 0xFF) / 255.0, (hex >> 8 & 0xFF) / 255.0,
               (hex & 0xFF) / 255.0};
  };
  const double position =
      std::clamp(std::isnan(t) ? 0.0 : t, 0.0, 1.0) * (anchors.size() - 1);
  const size_t k = std::min(static_cast<size_t>(position), anchors.size() - 2);
  const double w = position - k;
  const Rgb a = rgb(anchors[k]);
  const Rgb b = rgb(anchors[k + 1]);
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

constexpr Rgb kBlack{0.0, 0.0, 0.0};
constexpr Rgb kWhite{1.0, 1.0, 1.0};
constexpr Rgb kPaper{1.0, 1.0, 1.0};
constexpr Rgb kInk{0.13, 0.13, 0.13};

// Black on light cells, white on dark ones (relative luminance of sRGB
// components, threshold near the middle of viridis).
Rgb ContrastColor(Rgb fill) {
  const double luminance = 0.2126 * fill.r + 0.7152 * fill.g + 0.0722 * fill.b;
  return luminance > 0.45 ? kBlack : kWhite;
}

// Cell colours of the map alone, without values.
Rgb KindColor(char kind) {
  switch (kind) {
    case 'H':
      return {0.16, 0.23, 0.36};
    case 'G':
      return {0.99, 0.80, 0.22};
    default:
      return {0.86, 0.92, 0.97};
  }
}

// Holes in small cells coloured by values, in a colour their palette does
// not use: black below viridis' darkest #440154, and for RdBu, whose ends
// (#67001f, #053061) are near black, a mid grey without hue.
constexpr Rgb kSequentialHoleFill{0.0, 0.0, 0.0};
constexpr Rgb kSignedHoleFill{0.5, 0.5, 0.5};

// Sizes in pixels. Cells are as large as fits a grid of about kGridPixels,
// within [1, kMaxCellPixels]; a grid of more than kGridPixels cells a side gets
// one pixel per cell.
constexpr double kGridPixels = 576.0;
constexpr double kMaxCellPixels = 72.0;
constexpr double kMargin = 16.0;
constexpr double kTitleHeight = 28.0;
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

// About how wide `text` is in DejaVu Sans of `size` px: 0.59 em a character
// (0.66 em in bold), counting characters rather than UTF-8 bytes.
double TextWidth(std::string_view text, double size, bool bold) {
  const auto characters = std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  });
  return characters * size * (bold ? 0.66 : 0.59);
}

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

// An arrow for lake action `action` (0 left, 1 down, 2 right, 3 up) through
// `centre`, `length` long.
std::array<Point, 7> ArrowShape(int action, Point centre, double length) {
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
  static constexpr Point kDirections[] = {{-1, 0}, {0, 1}, {1, 0}, {0, -1}};
  const Point d = kDirections[action];
  std::array<Point, 7> shape;
  for (size_t i = 0; i < right.size(); ++i) {
    shape[i] = {centre.x + right[i].x * d.x - right[i].y * d.y,
                centre.y + right[i].x * d.y + right[i].y * d.x};
  }
  return shape;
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
  Rgb HoleFill() const {
    return diverging ? kSignedHoleFill : kSequentialHoleFill;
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
    canvas.Text({x + kLegendBarWidth + 6.0, y + 4.0}, StrFormat("%.3g", value),
                11.0, kInk, TextAnchor::kStart, false);
  }
}

// Marks sit in the cell's top-left corner, which arrows and numbers leave
// free: a dot for a hole, a flag for the start; a goal gets a square border,
// and terminal cells (no arrow) their letter in the middle where it fits.
void DrawMark(char kind, bool terminal, double x, double y, double cell,
              Rgb mark, Canvas& canvas) {
  if (kind == 'H') {
    canvas.Disc({x + 0.16 * cell, y + 0.16 * cell}, 0.1 * cell, mark, "hole");
  }
  if (kind == 'S') {
    const std::array<Point, 3> flag = {
        {{x, y}, {x + 0.3 * cell, y}, {x, y + 0.3 * cell}}};
    canvas.Polygon(flag, mark);
  }
  if (kind == 'G') {
    const double inset = 0.1 * cell;
    canvas.Frame(x + inset, y + inset, cell - 2 * inset, cell - 2 * inset,
                 std::max(1.0, 0.06 * cell), mark, "goal");
  }
  if (terminal && cell >= kMinLetterCellPixels) {
    canvas.Text({x + cell / 2, y + 0.6 * cell}, std::string(1, kind),
                0.3 * cell, mark, TextAnchor::kMiddle, true);
  }
}

// Whether holes are filled with their scale's hole fill rather than their
// value's colour.
bool HolesFilled(bool has_values, double cell) {
  return has_values && cell < kMinHoleDotCellPixels;
}

// The key entries of the cell marks as the grid shows them, in cells of
// `cell` pixels: vector cells carry marks; the heat map shows only colours.
std::vector<KeyEntry> MarkKey(bool has_values, double cell, Rgb hole_fill) {
  const bool marked = cell >= kMinVectorCellPixels;
  const auto entry = [marked](char kind, Rgb fill, std::string text) {
    return KeyEntry{[kind, fill, marked](double x, double y, Canvas& canvas) {
                      canvas.Rect(x, y, kKeyIcon, kKeyIcon, fill);
                      if (marked) {
                        DrawMark(kind, false, x, y, kKeyIcon,
                                 ContrastColor(fill), canvas);
                      }
                    },
                    std::move(text)};
  };
  // Each icon on its cell's fill: the kind's colour on the map alone; with
  // values, a frozen cell's.
  const auto fill = [has_values](char kind) {
    return KindColor(has_values ? 'F' : kind);
  };
  std::vector<KeyEntry> key;
  if (marked) key.push_back(entry('S', fill('S'), "start"));
  if (HolesFilled(has_values, cell)) {
    key.push_back(entry('H', hole_fill, "hole (its value not shown)"));
  } else {
    key.push_back(entry('H', fill('H'), "hole"));
  }
  // The heat map of values shows no goal.
  if (marked || !has_values) {
    key.push_back(entry('G', fill('G'), "goal (terminal)"));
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
  if (!title.empty()) {
    canvas.Text({kMargin, kMargin + 14.0}, title, 15.0, kInk,
                TextAnchor::kStart, true);
  }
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
      DrawMark(grid.cell_of_state(s), mdp.is_terminal(s), x, y, cell, mark,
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
      throw InvalidInput(StrFormat("%s state %d is not in 0..%d", what, s,
                                   mdp.num_states() - 1));
    }
    flags[s] = 1;
  }
  return flags;
}

// A key icon: a frame of `color` around a frozen cell.
KeyEntry FrameKey(Rgb color, const std::string& text) {
  return {[color](double x, double y, Canvas& canvas) {
            canvas.Rect(x, y, kKeyIcon, kKeyIcon, KindColor('F'));
            canvas.Frame(x, y, kKeyIcon, kKeyIcon, 2.0, color);
          },
          text};
}

double FrameWidth(double cell) { return std::max(1.0, 0.07 * cell); }

void CheckArrows(const Mdp& mdp, const DeterministicPolicy& policy) {
  if (policy.size() != static_cast<size_t>(mdp.num_states())) {
    throw InvalidInput(StrFormat("a policy of %zu actions for %d states",
                                 policy.size(), mdp.num_states()));
  }
  for (const int action : policy) {
    if (action < 0 || action > 3) {
      throw InvalidInput(StrFormat(
          "action %d has no arrow: grid pictures draw the lake actions 0 to 3",
          action));
    }
  }
}

// A marker for a value a log axis cannot show: a triangle pointing down with
// its tip at `tip`.
std::array<Point, 3> DownTriangle(Point tip) {
  return {{{tip.x - 4.5, tip.y - 8.0}, {tip.x + 4.5, tip.y - 8.0}, tip}};
}

// Curves: the plot area, its axes and a legend of the curves' names.
constexpr double kPlotWidth = 560.0;
constexpr double kPlotHeight = 340.0;
constexpr double kAxisLeft = 64.0;    // room for the y tick labels
constexpr double kAxisBottom = 44.0;  // room for the x tick labels and label

// Okabe and Ito's colour-blind-safe palette, most distinct first.
constexpr std::array<Rgb, 7> kCurveColors = {{{0.0, 0.447, 0.698},
                                              {0.835, 0.369, 0.0},
                                              {0.0, 0.620, 0.451},
                                              {0.800, 0.475, 0.655},
                                              {0.902, 0.624, 0.0},
                                              {0.337, 0.706, 0.914},
                                              {0.0, 0.0, 0.0}}};

// The distance of the ticks of [low, high]: 1, 2 or 5 times a power of ten,
// for four to eight ticks (the axis extends to the ticks around the data, so
// a coarser step would waste up to a step's room at each end).
double TickStep(double low, double high) {
  const double raw_step = (high - low) / 6.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw_step)));
  double step = magnitude;
  for (const double factor : {2.0, 5.0, 10.0}) {
    if (step >= raw_step) break;
    step = factor * magnitude;
  }
  return step;
}

// A value axis: linear with ticks `step` apart, or log10 with ticks at the
// decades.
struct Axis {
  double low = 0.0;
  double high = 1.0;
  bool log = false;
  double step = 1.0;

  double Position(double value) const {
    const double v = log ? std::log10(value) : value;
    return (v - low) / (high - low);
  }
  bool Shows(double value) const {
    return std::isfinite(value) && (!log || value > 0.0);
  }
  std::vector<double> Ticks() const {
    if (!log) {
      std::vector<double> ticks;
      const int count = static_cast<int>(std::round((high - low) / step));
      for (int k = 0; k <= count; ++k) {
        const double tick = low + k * step;
        ticks.push_back(std::abs(tick) < 1e-12 * step ? 0.0 : tick);
      }
      return ticks;
    }
    std::vector<double> ticks;
    const int first = static_cast<int>(std::ceil(low - 1e-9));
    const int last = static_cast<int>(std::floor(high + 1e-9));
    const int every = std::max(1, (last - first + 1) / 8);
    for (int k = first; k <= last; k += every)
      ticks.push_back(std::pow(10.0, k));
    return ticks;
  }
};

Axis FitAxis(const std::vector<const std::vector<double>*>& series, bool log) {
  Axis axis{std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(), log, 1.0};
  for (const std::vector<double>* values : series) {
    for (const double value : *values) {
      if (!axis.Shows(value)) continue;
      const double v = log ? std::log10(value) : value;
      axis.low = std::min(axis.low, v);
      axis.high = std::max(axis.high, v);
    }
  }
  if (axis.low > axis.high) {  // nothing to show
    axis.low = 0.0;
    axis.high = 1.0;
  }
  if (log) {
    axis.low = std::floor(axis.low);
    axis.high = std::max(std::ceil(axis.high), axis.low + 1.0);
    return axis;
  }
  if (axis.high - axis.low < 1e-12 * std::max(1.0, std::abs(axis.high))) {
    // Relative to the value: 0.5 is lost to rounding beyond 2^53.
    const double widening = std::max(0.5, 1e-9 * std::abs(axis.high));
    axis.low -= widening;
    axis.high += widening;
  }
  // Out to the ticks around the data, so that both ends are labelled.
  axis.step = TickStep(axis.low, axis.high);
  axis.low = std::floor(axis.low / axis.step + 1e-9) * axis.step;
  axis.high = std::ceil(axis.high / axis.step - 1e-9) * axis.step;
  return axis;
}

std::string TickLabel(double value, bool log) {
  if (log)
    return StrFormat("1e%d", static_cast<int>(std::lround(std::log10(value))));
  return StrFormat("%g", value);
}

// Draws with a canvas of `format` and returns the file's bytes.
template <typename DrawOn>
std::string Render(const Layout& layout, PictureFormat format,
                   DrawOn&& draw_on) {
  if (format == PictureFormat::kPng) {
    CairoCanvas canvas(layout.width, layout.height);
    draw_on(canvas);
    return canvas.Png();
  }
  SvgCanvas canvas(layout.width, layout.height);
  draw_on(canvas);
  return canvas.Svg();
}

}  // namespace

PictureFormat PictureFormatOfPath(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string extension = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (extension == "png") return PictureFormat::kPng;
  if (extension == "svg") return PictureFormat::kSvg;
  throw InvalidInput(
      StrFormat("%s: a picture file must end in .png or .svg", path.c_str()));
}

Rgb ViridisColor(double t) {
  // Viridis at t = 0, 1/9, ..., 1 (the colours of R's viridis(10), from
  // matplotlib's map): between these anchors the map is close to straight.
  static constexpr std::array<uint32_t, 10> kAnchors = {
      0x440154, 0x482878, 0x3E4A89, 0x31688E, 0x26828E,
      0x1F9E89, 0x35B779, 0x6DCD59, 0xB4DE2C, 0xFDE725};
  return InterpolatedColor(kAnchors, t);
}

Rgb DivergingColor(double t) {
  // ColorBrewer's 11-class RdBu, its middle class #f7f7f7 at t = 0.5.
  static constexpr std::array<uint32_t, 11> kAnchors = {
      0x67001F, 0xB2182B, 0xD6604D, 0xF4A582, 0xFDDBC7, 0xF7F7F7,
      0xD1E5F0, 0x92C5DE, 0x4393C3, 0x2166AC, 0x053061};
  return InterpolatedColor(kAnchors, t);
}

std::string DrawGridPicture(const Mdp& mdp, const GridPicture& picture,
                            PictureFormat format) {
  CheckGrid(mdp);
  if (!picture.values.empty() &&
      picture.values.size() != static_cast<size_t>(mdp.num_states())) {
    throw InvalidInput(StrFormat("%zu values for a grid of %d states",
                                 picture.values.size(), mdp.num_states()));
  }
  if (picture.policy != nullptr) CheckArrows(mdp, *picture.policy);
  const std::vector<uint8_t> framed =
      StateFlags(mdp, picture.framed_states, "framed");
  const bool has_values = !picture.values.empty();
  const ColorScale scale =
      has_values ? FitColorScale(picture.values, picture.scale) : ColorScale{};
  const GridLayout& grid = *mdp.grid();
  std::vector<KeyEntry> key =
      MarkKey(has_values, LayOutCell(grid), scale.HoleFill());
  if (!picture.framed_label.empty()) {
    key.push_back(FrameKey(kVermillion, picture.framed_label));
  }
  const Layout layout = LayOut(grid, picture.title, has_values, key);
  const bool holes_filled = HolesFilled(has_values, layout.cell);
  const auto fill_of = [&](int s) {
    const char kind = grid.cell_of_state(s);
    if (!has_values) return KindColor(kind);
    if (holes_filled && kind == 'H') return scale.HoleFill();
    return scale.ColorOf(picture.values[s]);
  };
  const auto content = [&](int s, double x, double y, double cell, Rgb mark,
                           Canvas& canvas) {
    // A terminal cell's value is 0 by definition; its letter says so.
    const bool number = picture.numbers && has_values && !mdp.is_terminal(s) &&
                        cell >= kMinNumberCellPixels;
    if (picture.policy != nullptr && !mdp.is_terminal(s) &&
        cell >= kMinArrowCellPixels) {
      const Point centre{x + cell / 2, y + cell * (number ? 0.42 : 0.5)};
      canvas.Polygon(ArrowShape((*picture.policy)[s], centre, 0.56 * cell),
                     mark, "arrow");
    }
    if (number) {
      canvas.Text({x + cell / 2, y + 0.9 * cell},
                  StrFormat("%.3f", picture.values[s]), 0.17 * cell, mark,
                  TextAnchor::kMiddle, false);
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
  return Render(layout, format, [&](Canvas& canvas) {
    DrawGrid(mdp, layout, picture.title, fill_of, content,
             picture.framed_states, key, canvas);
    if (has_values) {
      DrawLegend(layout, grid, picture.value_label, scale, canvas);
    }
  });
}

// Of the four corners a box can take between `first` (its top left at the
// top left) and `last` (its top left at the bottom right), the one that
// covers the fewest points of `lines`, each segment sampled along its length;
// top right first on a tie, where a legend is looked for.
Point LeastCoveredCorner(const std::vector<std::vector<Point>>& lines,
                         Point first, Point last, double width, double height) {
  const std::array<Point, 4> corners = {{{last.x, first.y},
                                         {last.x, last.y},
                                         {first.x, first.y},
                                         {first.x, last.y}}};
  std::array<int, 4> covered{};
  const auto cover = [&](Point p) {
    for (size_t c = 0; c < corners.size(); ++c) {
      covered[c] += p.x >= corners[c].x && p.x <= corners[c].x + width &&
                    p.y >= corners[c].y && p.y <= corners[c].y + height;
    }
  };
  constexpr int kSamplesPerSegment = 16;
  for (const std::vector<Point>& line : lines) {
    // A curve of one point is drawn as a dot, which a box would hide whole:
    // it weighs as much as a segment.
    if (line.size() == 1) {
      for (int j = 0; j < kSamplesPerSegment; ++j) cover(line[0]);
    }
    for (size_t i = 0; i + 1 < line.size(); ++i) {
      for (int j = 0; j < kSamplesPerSegment; ++j) {
        const double t = (j + 0.5) / kSamplesPerSegment;
        cover({line[i].x + t * (line[i + 1].x - line[i].x),
               line[i].y + t * (line[i + 1].y - line[i].y)});
      }
    }
  }
  return corners[std::min_element(covered.begin(), covered.end()) -
                 covered.begin()];
}

std::string DrawCurves(const CurvePicture& picture, PictureFormat format) {
  if (picture.curves.empty()) throw InvalidInput("a plot needs a curve");
  std::vector<const std::vector<double>*> xs;
  std::vector<const std::vector<double>*> ys;
  for (const Curve& curve : picture.curves) {
    if (curve.x.size() != curve.y.size()) {
      throw InvalidInput(StrFormat("curve '%s' has %zu x and %zu y values",
                                   curve.name.c_str(), curve.x.size(),
                                   curve.y.size()));
    }
    xs.push_back(&curve.x);
    ys.push_back(&curve.y);
  }
  const Axis x_axis = FitAxis(xs, picture.log_x);
  const Axis y_axis = FitAxis(ys, picture.log_y);
  const double left = kMargin + kAxisLeft;
  // The y label sits above the plot, under the title.
  const double top =
      kMargin + (picture.title.empty() ? 0.0 : kTitleHeight) + 18.0;
  Layout layout;
  layout.width = static_cast<int>(left + kPlotWidth + kMargin);
  layout.height = static_cast<int>(top + kPlotHeight + kAxisBottom + kMargin);
  const auto to_pixel = [&](double x, double y) {
    return Point{left + x_axis.Position(x) * kPlotWidth,
                 top + (1.0 - y_axis.Position(y)) * kPlotHeight};
  };
  return Render(layout, format, [&](Canvas& canvas) {
    canvas.Rect(0, 0, layout.width, layout.height, kPaper);
    if (!picture.title.empty()) {
      canvas.Text({kMargin, kMargin + 14.0}, picture.title, 15.0, kInk,
                  TextAnchor::kStart, true);
    }
    constexpr Rgb kGridLine{0.88, 0.88, 0.88};
    for (const double tick : y_axis.Ticks()) {
      const double y =
          to_pixel(x_axis.log ? std::pow(10.0, x_axis.low) : x_axis.low, tick)
              .y;
      canvas.Rect(left, y - 0.5, kPlotWidth, 1.0, kGridLine);
      canvas.Text({left - 6.0, y + 4.0}, TickLabel(tick, y_axis.log), 11.0,
                  kInk, TextAnchor::kEnd, false);
    }
    for (const double tick : x_axis.Ticks()) {
      const double x = left + x_axis.Position(tick) * kPlotWidth;
      canvas.Rect(x - 0.5, top, 1.0, kPlotHeight, kGridLine);
      canvas.Text({x, top + kPlotHeight + 16.0}, TickLabel(tick, x_axis.log),
                  11.0, kInk, TextAnchor::kMiddle, false);
    }
    canvas.Frame(left, top, kPlotWidth, kPlotHeight, 1.0, kInk);
    canvas.Text({left + kPlotWidth / 2, top + kPlotHeight + 36.0},
                picture.x_label, 12.0, kInk, TextAnchor::kMiddle, false);
    canvas.Text({kMargin, top - 6.0}, picture.y_label, 12.0, kInk,
                TextAnchor::kStart, false);
    std::vector<std::vector<Point>> lines(picture.curves.size());
    // A log axis has no place for values <= 0: each is a triangle on the
    // bottom edge pointing down, so that none is left out unseen.
    std::vector<std::vector<Point>> below(picture.curves.size());
    for (size_t k = 0; k < picture.curves.size(); ++k) {
      const Curve& curve = picture.curves[k];
      const Rgb color = kCurveColors[k % kCurveColors.size()];
      for (size_t i = 0; i < curve.x.size(); ++i) {
        if (!x_axis.Shows(curve.x[i])) continue;
        if (y_axis.Shows(curve.y[i])) {
          lines[k].push_back(to_pixel(curve.x[i], curve.y[i]));
        } else if (y_axis.log && curve.y[i] <= 0.0) {
          below[k].push_back({to_pixel(curve.x[i], 1.0).x, top + kPlotHeight});
        }
      }
      canvas.Polyline(lines[k], color, 2.0, "curve");
      if (lines[k].size() == 1) canvas.Disc(lines[k][0], 3.0, color);
      for (const Point& point : below[k]) {
        canvas.Polygon(DownTriangle(point), color, "at-or-below-zero");
      }
    }
    const bool any_below = std::any_of(
        below.begin(), below.end(),
        [](const std::vector<Point>& points) { return !points.empty(); });
    // The legend is as wide as its longest line, on a box of paper in the
    // corner it hides least of.
    const std::string below_text = "≤ 0, below the log axis";
    double longest_name = any_below ? TextWidth(below_text, 11.0, false) : 0.0;
    for (const Curve& curve : picture.curves) {
      longest_name = std::max(longest_name, TextWidth(curve.name, 11.0, false));
    }
    const size_t rows = picture.curves.size() + (any_below ? 1 : 0);
    const double box_width = 30.0 + longest_name + 12.0;
    const double box_height = 18.0 * rows + 6.0;
    for (std::vector<Point>& points : below) {
      // A dot's weight each, as the corner's choice counts them.
      for (const Point& point : points) lines.push_back({point});
    }
    const Point corner =
        LeastCoveredCorner(lines, {left + 6.0, top + 6.0},
                           {left + kPlotWidth - 6.0 - box_width,
                            top + kPlotHeight - 6.0 - box_height},
                           box_width, box_height);
    canvas.Rect(corner.x, corner.y, box_width, box_height, kPaper);
    canvas.Frame(corner.x, corner.y, box_width, box_height, 1.0, kGridLine,
                 "legend");
    const double key_x = corner.x + 6.0;
    for (size_t k = 0; k < picture.curves.size(); ++k) {
      const Rgb color = kCurveColors[k % kCurveColors.size()];
      const double key_y = corner.y + 16.0 + 18.0 * k;
      const std::array<Point, 2> sample = {
          {{key_x, key_y - 4.0}, {key_x + 24.0, key_y - 4.0}}};
      canvas.Polyline(sample, color, 2.0);
      canvas.Text({key_x + 30.0, key_y}, picture.curves[k].name, 11.0, kInk,
                  TextAnchor::kStart, false);
    }
    if (any_below) {
      const double key_y = corner.y + 16.0 + 18.0 * picture.curves.size();
      canvas.Polygon(DownTriangle({key_x + 12.0, key_y}), kInk);
      canvas.Text({key_x + 30.0, key_y}, below_text, 11.0, kInk,
                  TextAnchor::kStart, false);
    }
  });
}

void SetPicture(OutputFiles& outputs, const std::string& option,
                const std::function<std::string(PictureFormat)>& draw) {
  outputs.Set(option, draw(PictureFormatOfPath(outputs.path(option))));
}

}  // namespace bellman
