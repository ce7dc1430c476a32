#include "bellman/tools/drawing/line_chart.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/strings.h"
#include "bellman/tools/drawing/canvas.h"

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
    return internal::StrFormat(
        "1e%d", static_cast<int>(std::lround(std::log10(value))));
  return internal::StrFormat("%g", value);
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

}  // namespace

std::string DrawCurves(const CurvePicture& picture, PictureFormat format) {
  if (picture.curves.empty()) throw InvalidInput("a plot needs a curve");
  std::vector<const std::vector<double>*> xs;
  std::vector<const std::vector<double>*> ys;
  for (const Curve& curve : picture.curves) {
    if (curve.x.size() != curve.y.size()) {
      throw InvalidInput(internal::StrFormat(
          "curve '%s' has %zu x and %zu y values", curve.name.c_str(),
          curve.x.size(), curve.y.size()));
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
  const int width = static_cast<int>(left + kPlotWidth + kMargin);
  const int height =
      static_cast<int>(top + kPlotHeight + kAxisBottom + kMargin);
  const auto to_pixel = [&](double x, double y) {
    return Point{left + x_axis.Position(x) * kPlotWidth,
                 top + (1.0 - y_axis.Position(y)) * kPlotHeight};
  };
  return internal::DrawPicture(width, height, format, [&](Canvas& canvas) {
    canvas.Rect(0, 0, width, height, kPaper);
    internal::DrawTitle(picture.title, canvas);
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

}  // namespace bellman
