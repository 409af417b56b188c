#include "svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace arbor::report {

void PlotRange::include(double x, double y) {
  x0 = std::min(x0, x);
  x1 = std::max(x1, x);
  y0 = std::min(y0, y);
  y1 = std::max(y1, y);
}

void PlotRange::pad(double fraction) {
  const double dx = std::max(x1 - x0, 1e-3), dy = std::max(y1 - y0, 1e-3);
  x0 -= fraction * dx;
  x1 += fraction * dx;
  y0 -= fraction * dy;
  y1 += fraction * dy;
  if (x1 - x0 < 1e-3) x1 = x0 + 1e-3;
  if (y1 - y0 < 1e-3) y1 = y0 + 1e-3;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  const double span = hi - lo;
  if (!(span > 0.0) || !std::isfinite(span)) return {lo};
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * span; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

SvgPlot::SvgPlot(int width_px, int height_px, PlotRange range, bool equal_aspect)
    : width_(width_px), height_(height_px), range_(range) {
  if (!equal_aspect) return;
  // Widen the shorter side so that a metre spans as many pixels in x as in y.
  const double w = width_ - left_ - right_, h = height_ - top_ - bottom_;
  const double sx = (range_.x1 - range_.x0) / w, sy = (range_.y1 - range_.y0) / h;
  if (sx > sy) {
    const double c = 0.5 * (range_.y0 + range_.y1), half = 0.5 * sx * h;
    range_.y0 = c - half;
    range_.y1 = c + half;
  } else {
    const double c = 0.5 * (range_.x0 + range_.x1), half = 0.5 * sy * w;
    range_.x0 = c - half;
    range_.x1 = c + half;
  }
}

double SvgPlot::px(double x) const {
  return left_ + (x - range_.x0) / (range_.x1 - range_.x0) * (width_ - left_ - right_);
}

double SvgPlot::py(double y) const {
  return height_ - bottom_ - (y - range_.y0) / (range_.y1 - range_.y0) * (height_ - top_ - bottom_);
}

void SvgPlot::axes(const std::string& x_label, const std::string& y_label) {
  const double xl = left_, xr = width_ - right_, yt = top_, yb = height_ - bottom_;
  std::string s = "<g class=\"axes\">";
  for (double t : nice_ticks(range_.x0, range_.x1, 8)) {
    s += fmt::format("<line class=\"grid\" x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\"/>",
                     px(t), yt, yb);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{:g}</text>", px(t), yb + 16, t);
  }
  for (double t : nice_ticks(range_.y0, range_.y1, 6)) {
    s += fmt::format("<line class=\"grid\" x1=\"{1:.1f}\" y1=\"{0:.1f}\" x2=\"{2:.1f}\" y2=\"{0:.1f}\"/>",
                     py(t), xl, xr);
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{:g}</text>", xl - 6, py(t) + 4, t);
  }
  s += fmt::format("<rect class=\"frame\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\"/>", xl,
                   yt, xr - xl, yb - yt);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{}</text>", 0.5 * (xl + xr),
                   height_ - 8, html_escape(x_label));
  s += fmt::format(
      "<text transform=\"translate(14 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text></g>\n",
      0.5 * (yt + yb), html_escape(y_label));
  body_ = s + body_;  // under the data
}

void SvgPlot::polyline(const std::vector<Eigen::Vector2d>& points, const std::string& color, double width_px,
                       bool dashed, const std::string& css_class) {
  if (points.empty()) return;
  const std::size_t stride = std::max<std::size_t>(1, points.size() / 4000);
  std::string pts;
  for (std::size_t i = 0; i < points.size(); i += stride)
    pts += fmt::format("{:.1f},{:.1f} ", px(points[i].x()), py(points[i].y()));
  if ((points.size() - 1) % stride != 0)
    pts += fmt::format("{:.1f},{:.1f}", px(points.back().x()), py(points.back().y()));
  body_ += fmt::format(
      "<polyline class=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"{} "
      "points=\"{}\"/>\n",
      css_class, color, width_px, dashed ? " stroke-dasharray=\"6 4\"" : "", pts);
}

void SvgPlot::segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const std::string& color,
                      double width_px, const std::string& css_class) {
  body_ += fmt::format(
      "<line class=\"{}\" x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
      "stroke-width=\"{}\"/>\n",
      css_class, px(a.x()), py(a.y()), px(b.x()), py(b.y()), color, width_px);
}

void SvgPlot::marker(const Eigen::Vector2d& p, const std::string& color, double radius_px,
                     const std::string& title) {
  body_ +=
      fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{}\" fill=\"{}\"><title>{}</title></circle>\n",
                  px(p.x()), py(p.y()), radius_px, color, html_escape(title));
}

void SvgPlot::legend(const std::vector<LegendEntry>& entries) {
  const double x = left_ + 10, y = top_ + 10;
  std::string s = fmt::format(
      "<g class=\"legend\"><rect x=\"{}\" y=\"{}\" width=\"190\" height=\"{}\" fill=\"white\" "
      "fill-opacity=\"0.85\" stroke=\"#999\"/>",
      x, y, 8 + 18 * entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double yy = y + 16 + 18.0 * static_cast<double>(i);
    s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"3\"{}/>",
                     x + 8, yy - 4, x + 36, yy - 4, entries[i].color,
                     entries[i].dashed ? " stroke-dasharray=\"6 4\"" : "");
    s += fmt::format("<text x=\"{}\" y=\"{}\">{}</text>", x + 44, yy, html_escape(entries[i].label));
  }
  body_ += s + "</g>\n";
}

std::string SvgPlot::str(const std::string& id, const std::string& title) const {
  return fmt::format(
      "<svg id=\"{}\" class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" "
      "viewBox=\"0 0 {} {}\" role=\"img\"><title>{}</title>\n{}</svg>\n",
      id, width_, height_, width_, height_, html_escape(title), body_);
}

std::string bar_chart_svg(const std::string& id, const std::string& title,
                          const std::vector<std::string>& categories,
                          const std::vector<std::pair<std::string, std::string>>& series,
                          const std::vector<std::vector<double>>& values, const std::string& value_label) {
  const double bar_h = 12, group_gap = 10, label_w = 110, top = 10, width = 620;
  const double group_h = bar_h * static_cast<double>(series.size()) + group_gap;
  const double height = top + group_h * static_cast<double>(categories.size()) + 40;
  double vmax = 0.0;
  for (const auto& row : values)
    for (double v : row) vmax = std::max(vmax, v);
  if (!(vmax > 0.0)) vmax = 1.0;
  const double plot_w = width - label_w - 70;
  std::string s;
  for (std::size_t c = 0; c < categories.size(); ++c) {
    const double gy = top + group_h * static_cast<double>(c);
    s += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>", label_w - 8,
                     gy + 0.5 * (group_h - group_gap) + 4, html_escape(categories[c]));
    for (std::size_t k = 0; k < series.size(); ++k) {
      const double v = values[k][c], y = gy + bar_h * static_cast<double>(k);
      s += fmt::format(
          "<rect class=\"bar\" x=\"{}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{}\" fill=\"{}\"><title>{}: "
          "{} "
          "{:.3f} {}</title></rect>",
          label_w, y, std::max(0.5, v / vmax * plot_w), bar_h - 2, series[k].second,
          html_escape(series[k].first), html_escape(categories[c]), v, html_escape(value_label));
      s += fmt::format("<text class=\"value\" x=\"{:.1f}\" y=\"{:.1f}\">{:.2f}</text>",
                       label_w + std::max(0.5, v / vmax * plot_w) + 4, y + bar_h - 3, v);
    }
  }
  double lx = label_w;
  const double ly = height - 14;
  for (const auto& [label, color] : series) {
    s += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"12\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{}</text>",
        lx, ly - 10, color, lx + 16, ly, html_escape(label));
    lx += 24 + 8.0 * static_cast<double>(label.size());
  }
  return fmt::format(
      "<svg id=\"{}\" class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{:.0f}\" "
      "viewBox=\"0 0 {} {:.0f}\" role=\"img\"><title>{}</title>\n{}\n</svg>\n",
      id, width, height, width, height, html_escape(title), s);
}

}  // namespace arbor::report
