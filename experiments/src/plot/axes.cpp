#include "axes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/font.hpp"

namespace loom::experiments::plot {

using render::draw_line;
using render::draw_text;
using render::fill_rect;
using render::stroke_rect;
using render::text_height;
using render::text_width;

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

std::string format_tick(double v, double step) {
  char buf[40];
  if (std::abs(v) >= 1e6 || (v != 0 && std::abs(v) < 1e-4)) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }
  // Fewest decimals that write the step exactly (0.25 -> 2, 0.2 -> 1, 5 -> 0).
  int decimals = 0;
  for (double scaled = step; decimals < 6 && std::abs(scaled - std::round(scaled)) > 1e-6 * std::max(1.0, scaled);
       scaled *= 10)
    ++decimals;
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

Colour series_colour(int i) {
  // Twelve distinguishable colours (a study has up to about ten variants per scene).
  static const Colour palette[12] = {{0.12, 0.47, 0.71}, {0.89, 0.35, 0.05}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                                     {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.5, 0.5, 0.5},
                                     {0.74, 0.74, 0.13}, {0.09, 0.75, 0.81}, {0.0, 0.0, 0.0}, {0.99, 0.75, 0.44}};
  return palette[((i % 12) + 12) % 12];
}

namespace detail {

Axes draw_axes(Image& img, double x0, double x1, double y0, double y1, const PlotStyle& style) {
  Axes a;
  a.text_scale = std::max(1, style.height / 900 + 1);
  const int ts = a.text_scale, th = text_height(ts);
  if (!(x1 > x0)) x0 -= 0.5, x1 += 0.5;
  if (!(y1 > y0)) {
    const double pad = y0 == 0 ? 1.0 : 0.05 * std::abs(y0);
    y0 -= pad, y1 += pad;
  }
  const std::vector<double> yt = nice_ticks(y0, y1);
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  // Extend y outward to whole ticks; x stays tight to the data.
  y0 = std::floor(y0 / ystep + 1e-9) * ystep;
  y1 = std::ceil(y1 / ystep - 1e-9) * ystep;
  const std::vector<double> yticks = nice_ticks(y0, y1);
  int label_w = 0;
  for (double t : yticks) label_w = std::max(label_w, text_width(format_tick(t, ystep), ts));
  a.left = 14 * ts + th + label_w;
  a.right = style.width - 16 * ts;
  a.top = (style.title.empty() ? 12 : 26) * ts;
  a.bottom = style.height - (18 * ts + 2 * th);
  if (a.right - a.left < 20 || a.bottom - a.top < 20)
    throw Error("plot: " + std::to_string(style.width) + "x" + std::to_string(style.height) + " is too small");
  a.x0 = x0, a.x1 = x1, a.y0 = y0, a.y1 = y1;

  const Colour ink{0.1, 0.1, 0.1}, grid{0.9, 0.9, 0.9};
  const std::vector<double> xticks = nice_ticks(x0, x1, std::max(2, (a.right - a.left) / (60 * ts)));
  const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
  for (double t : yticks) {
    const int y = static_cast<int>(std::lround(a.py(t)));
    fill_rect(img, a.left, y, a.right - a.left, 1, grid);
    fill_rect(img, a.left - 4 * ts, y, 4 * ts, std::max(1, ts), ink);
    const std::string s = format_tick(t, ystep);
    draw_text(img, a.left - 6 * ts - text_width(s, ts), y - th / 2, s, ink, ts);
  }
  for (double t : xticks) {
    const int x = static_cast<int>(std::lround(a.px(t)));
    fill_rect(img, x, a.top, 1, a.bottom - a.top, grid);
    fill_rect(img, x, a.bottom, std::max(1, ts), 4 * ts, ink);
    const std::string s = format_tick(t, xstep);
    draw_text(img, x - text_width(s, ts) / 2, a.bottom + 7 * ts, s, ink, ts);
  }
  stroke_rect(img, a.left, a.top, a.right - a.left + 1, a.bottom - a.top + 1, ink, std::max(1, ts));
  if (!style.x_label.empty())
    draw_text(img, (a.left + a.right - text_width(style.x_label, ts)) / 2, a.bottom + 12 * ts + th, style.x_label, ink, ts);
  if (!style.y_label.empty())
    draw_text(img, 5 * ts, (a.top + a.bottom + text_width(style.y_label, ts)) / 2, style.y_label, ink, ts,
              render::TextDirection::Up);
  if (!style.title.empty())
    draw_text(img, (style.width - text_width(style.title, ts)) / 2, 9 * ts, style.title, ink, ts);
  return a;
}

void draw_clipped(Image& img, const Axes& a, double xa, double ya, double xb, double yb, const Colour& c, double w) {
  // Liang-Barsky against the plot rectangle, in pixels.
  double x0 = a.px(xa), y0 = a.py(ya), x1 = a.px(xb), y1 = a.py(yb);
  double t0 = 0, t1 = 1;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - a.left, a.right - x0, y0 - a.top, a.bottom - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0) t0 = std::max(t0, r);
    else t1 = std::min(t1, r);
    if (t0 > t1) return;
  }
  draw_line(img, x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy, c, w);
}

void draw_legend_box(Image& img, const Axes& a, const std::vector<std::string>& names, const std::vector<Colour>& colours) {
  const int ts = a.text_scale, th = text_height(ts), row = th + 6 * ts, swatch = 14 * ts;
  int w = 0;
  for (const auto& n : names) w = std::max(w, text_width(n, ts));
  const int box_w = w + swatch + 18 * ts, box_h = static_cast<int>(names.size()) * row + 8 * ts;
  const int x = a.right - box_w - 8 * ts, y = a.top + 8 * ts;
  fill_rect(img, x, y, box_w, box_h, {1, 1, 1});
  stroke_rect(img, x, y, box_w, box_h, {0.6, 0.6, 0.6});
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int ry = y + 4 * ts + static_cast<int>(i) * row;
    fill_rect(img, x + 6 * ts, ry + row / 2 - ts - 1, swatch, 2 * ts + 1, colours[i]);
    draw_text(img, x + 12 * ts + swatch, ry + (row - th) / 2, names[i], {0.1, 0.1, 0.1}, ts);
  }
}

}  // namespace detail
}  // namespace loom::experiments::plot
