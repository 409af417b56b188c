#pragma once
// A small SVG plot: data ranges mapped onto a pixel box with axes, "nice" ticks, polylines,
// segments, bars and a legend. The report draws all of its figures with it, so the page needs no
// plotting library.
#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace arbor::report {

struct PlotRange {
  double x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;
  /// Grows the range to include p.
  void include(double x, double y);
  /// Adds `fraction` of the span on every side (and a minimum span, so a flat range still draws).
  void pad(double fraction);
};

struct LegendEntry {
  std::string label, color;
  bool dashed = false;
};

class SvgPlot {
 public:
  /// `equal_aspect`: one metre is as long in x as in y (top views); the range is widened to fit.
  SvgPlot(int width_px, int height_px, PlotRange range, bool equal_aspect);

  /// Frame, grid, ticks and axis labels.
  void axes(const std::string& x_label, const std::string& y_label);
  /// `points` as (x, y); thinned to at most ~4000 vertices, which is more than the plot's pixels.
  void polyline(const std::vector<Eigen::Vector2d>& points, const std::string& color, double width_px,
                bool dashed = false, const std::string& css_class = "");
  void segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& color, double width_px,
               const std::string& css_class = "");
  void marker(const Eigen::Vector2d& p, const std::string& color, double radius_px, const std::string& title);
  /// Legend box in the top-left corner of the plot area.
  void legend(const std::vector<LegendEntry>& entries);
  /// The finished <svg> element, with `title` as its accessible title and `id` as its id.
  std::string str(const std::string& id, const std::string& title) const;

  double px(double x) const;
  double py(double y) const;

 private:
  int width_, height_;
  double left_ = 64, right_ = 16, top_ = 16, bottom_ = 44;
  PlotRange range_;
  std::string body_;
};

/// A horizontal grouped bar chart: one group per category, one bar per series (values >= 0).
std::string bar_chart_svg(const std::string& id, const std::string& title,
                          const std::vector<std::string>& categories,
                          const std::vector<std::pair<std::string, std::string>>& series,  // (label, colour)
                          const std::vector<std::vector<double>>& values,  // [series][category]
                          const std::string& value_label);

/// Text safe inside HTML and SVG elements and attributes.
std::string html_escape(const std::string& text);

/// Tick positions for [lo, hi]: steps of 1, 2 or 5 x 10^k, about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target);

}  // namespace arbor::report
