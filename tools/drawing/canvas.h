#ifndef BELLMAN_TOOLS_DRAWING_CANVAS_H_
#define BELLMAN_TOOLS_DRAWING_CANVAS_H_

#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "bellman/mdp/grid_layout.h"
#include "bellman/tools/drawing/picture_format.h"

// What the pictures draw on, shared by the grid pictures and the line charts;
// not part of the drawing library's interface.
namespace bellman::internal {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

enum class TextAnchor { kStart, kMiddle, kEnd };

// What the drawing routines need of a surface. Calls are per cell at most,
// and large grids go through Raster, so a virtual call here costs nothing
// that matters.
class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void Rect(double x, double y, double width, double height,
                    Rgb fill) = 0;
  // A grid cell: a rectangle that the SVG marks with its state.
  virtual void Cell(int state, double x, double y, double size, Rgb fill) = 0;
  // `role` names the shape for scripts reading the SVG (its class: "arrow",
  // "hole"), or is empty.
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

// The bytes of a `width` x `height` picture file of `format` that `draw`
// paints.
std::string DrawPicture(int width, int height, PictureFormat format,
                        const std::function<void(Canvas&)>& draw);

// What every picture shares: the paper, the ink of its text and lines, the
// margin around it and the band of its title.
inline constexpr Rgb kPaper{1.0, 1.0, 1.0};
inline constexpr Rgb kInk{0.13, 0.13, 0.13};
inline constexpr double kMargin = 16.0;
inline constexpr double kTitleHeight = 28.0;

// The title in the top band, if there is one.
void DrawTitle(const std::string& title, Canvas& canvas);

// About how wide `text` is in DejaVu Sans of `size` px: 0.59 em a character
// (0.66 em in bold), counting characters rather than UTF-8 bytes.
double TextWidth(std::string_view text, double size, bool bold);

}  // namespace bellman::internal

#endif  // BELLMAN_TOOLS_DRAWING_CANVAS_H_
