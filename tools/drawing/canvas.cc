#include "bellman/tools/drawing/canvas.h"

#include <cairo.h>

#include <algorithm>
#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <cmath>
#include <cstdint>
#include <memory>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"

namespace bellman::internal {
namespace {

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
      throw InvalidInput(internal::StrFormat(
          "cairo could not make a %dx%d image", width, height));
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
  return internal::StrFormat("#%06x", OpaquePixel(color) & 0xFFFFFFu);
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
    svg_ = internal::StrFormat(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
        "viewBox=\"0 0 %d %d\" font-family=\"DejaVu Sans, sans-serif\">\n",
        width, height, width, height);
  }

  void Rect(double x, double y, double width, double height,
            Rgb fill) override {
    svg_ += internal::StrFormat(
        "<rect x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" height=\"%.6g\" "
        "fill=\"%s\"/>\n",
        x, y, width, height, SvgColor(fill).c_str());
  }
  void Cell(int state, double x, double y, double size, Rgb fill) override {
    svg_ += internal::StrFormat(
        "<rect class=\"cell\" data-state=\"%d\" x=\"%.6g\" y=\"%.6g\" "
        "width=\"%.6g\" height=\"%.6g\" fill=\"%s\"/>\n",
        state, x, y, size, size, SvgColor(fill).c_str());
  }
  void Polygon(std::span<const Point> points, Rgb fill,
               std::string_view role) override {
    svg_ += "<polygon" + RoleAttribute(role) + " points=\"";
    for (const Point& point : points) {
      svg_ += internal::StrFormat("%.6g,%.6g ", point.x, point.y);
    }
    svg_ += internal::StrFormat("\" fill=\"%s\"/>\n", SvgColor(fill).c_str());
  }
  void Disc(Point centre, double radius, Rgb fill,
            std::string_view role) override {
    svg_ += "<circle" + RoleAttribute(role);
    svg_ += internal::StrFormat(
        " cx=\"%.6g\" cy=\"%.6g\" r=\"%.6g\" fill=\"%s\"/>\n", centre.x,
        centre.y, radius, SvgColor(fill).c_str());
  }
  void Polyline(std::span<const Point> points, Rgb color, double width,
                std::string_view role) override {
    svg_ += "<polyline" + RoleAttribute(role) + " points=\"";
    for (const Point& point : points) {
      svg_ += internal::StrFormat("%.6g,%.6g ", point.x, point.y);
    }
    svg_ += internal::StrFormat(
        "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.6g\" "
        "stroke-linejoin=\"round\"/>\n",
        SvgColor(color).c_str(), width);
  }
  void Frame(double x, double y, double width, double height, double line,
             Rgb color, std::string_view role) override {
    svg_ += "<rect" + RoleAttribute(role);
    svg_ += internal::StrFormat(
        " x=\"%.6g\" y=\"%.6g\" width=\"%.6g\" height=\"%.6g\" "
        "fill=\"none\" stroke=\"%s\" stroke-width=\"%.6g\"/>\n",
        x + line / 2, y + line / 2, width - line, height - line,
        SvgColor(color).c_str(), line);
  }
  void Text(Point at, const std::string& text, double size, Rgb color,
            TextAnchor anchor, bool bold) override {
    static const char* const kAnchors[] = {"start", "middle", "end"};
    svg_ += internal::StrFormat(
        "<text x=\"%.6g\" y=\"%.6g\" font-size=\"%.6g\" fill=\"%s\" "
        "text-anchor=\"%s\"%s>%s</text>\n",
        at.x, at.y, size, SvgColor(color).c_str(),
        kAnchors[static_cast<int>(anchor)], bold ? " font-weight=\"bold\"" : "",
        internal::XmlEscaped(text).c_str());
  }
  void Raster(double x, double y, int cols, int rows, double cell,
              std::span<const Rgb> colors) override {
    const SurfacePtr image = CellImage(cols, rows, colors);
    svg_ += internal::StrFormat(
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

}  // namespace

std::string DrawPicture(int width, int height, PictureFormat format,
                        const std::function<void(Canvas&)>& draw) {
  if (format == PictureFormat::kPng) {
    CairoCanvas canvas(width, height);
    draw(canvas);
    return canvas.Png();
  }
  SvgCanvas canvas(width, height);
  draw(canvas);
  return canvas.Svg();
}

void DrawTitle(const std::string& title, Canvas& canvas) {
  if (title.empty()) return;
  canvas.Text({kMargin, kMargin + 14.0}, title, 15.0, kInk, TextAnchor::kStart,
              true);
}

double TextWidth(std::string_view text, double size, bool bold) {
  const auto characters = std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  });
  return characters * size * (bold ? 0.66 : 0.59);
}

}  // namespace bellman::internal
