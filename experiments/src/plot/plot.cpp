#include "loom/experiments/plot/plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "axes.hpp"
#include "loom/core/errors.hpp"

namespace loom::experiments::plot {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kFillOpacity = 0.18;  // histogram fill under each outline
}  // namespace

Image line_plot(const std::vector<Series>& series, const PlotStyle& style) {
  if (series.empty()) throw Error("line plot '" + style.title + "': no series");
  double x0 = kInf, x1 = -kInf, y0 = style.y_from_zero ? 0.0 : kInf, y1 = style.y_from_zero ? 0.0 : -kInf;
  bool any = false;
  for (const auto& s : series) {
    if (s.x.size() != s.y.size())
      throw Error("line plot '" + style.title + "': series '" + s.name + "' has " + std::to_string(s.x.size()) +
                  " x values and " + std::to_string(s.y.size()) + " y values");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      any = true;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  }
  if (!any) throw Error("line plot '" + style.title + "': no finite data point");
  Image img(style.width, style.height, {1, 1, 1});
  const detail::Axes a = detail::draw_axes(img, x0, x1, y0, y1, style);
  std::vector<std::string> names;
  std::vector<Colour> colours;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const Colour c = series_colour(static_cast<int>(k));
    bool have_prev = false;
    double px = 0, py = 0;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        have_prev = false;
        continue;
      }
      if (have_prev) detail::draw_clipped(img, a, px, py, s.x[i], s.y[i], c, style.line_width);
      else if (i + 1 == s.x.size() || !std::isfinite(s.x[i + 1]) || !std::isfinite(s.y[i + 1]))
        detail::draw_clipped(img, a, s.x[i], s.y[i], s.x[i], s.y[i], c, style.line_width * 2);  // lone point
      px = s.x[i], py = s.y[i], have_prev = true;
    }
    if (!s.name.empty()) names.push_back(s.name), colours.push_back(c);
  }
  if (style.legend && !names.empty()) detail::draw_legend_box(img, a, names, colours);
  return img;
}

Image histogram_plot(const std::vector<Histogram>& hists, const HistogramStyle& style) {
  if (hists.empty()) throw Error("histogram '" + style.title + "': no series");
  if (style.bins < 1) throw Error("histogram '" + style.title + "': bins must be at least 1");
  double lo = kInf, hi = -kInf;
  for (const auto& h : hists)
    for (double v : h.values)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) throw Error("histogram '" + style.title + "': no finite value");
  if (style.lo) lo = *style.lo;
  if (style.hi) hi = *style.hi;
  if (!(hi > lo)) hi = lo + (lo == 0 ? 1.0 : 0.01 * std::abs(lo));
  const double width = (hi - lo) / style.bins;
  std::vector<std::vector<double>> heights;
  double top = 0;
  for (const auto& h : hists) {
    std::vector<double> counts(style.bins, 0.0);
    long n = 0;
    for (double v : h.values) {
      if (!std::isfinite(v)) continue;
      const int b = std::clamp(static_cast<int>(std::floor((v - lo) / width)), 0, style.bins - 1);
      counts[b] += 1, ++n;
    }
    if (style.share && n > 0)
      for (double& c : counts) c *= 100.0 / n;
    for (double c : counts) top = std::max(top, c);
    heights.push_back(std::move(counts));
  }
  Image img(style.width, style.height, {1, 1, 1});
  PlotStyle ps = style;
  if (ps.y_label.empty()) ps.y_label = style.share ? "% of values" : "count";
  const detail::Axes a = detail::draw_axes(img, lo, hi, 0.0, top, ps);
  std::vector<std::string> names;
  std::vector<Colour> colours;
  for (std::size_t k = 0; k < hists.size(); ++k) {
    const Colour c = series_colour(static_cast<int>(k));
    const auto& hk = heights[k];
    for (int b = 0; b < style.bins; ++b) {
      const int xa = static_cast<int>(std::lround(a.px(lo + b * width)));
      const int xb = static_cast<int>(std::lround(a.px(lo + (b + 1) * width)));
      const int yt = static_cast<int>(std::lround(a.py(hk[b])));
      for (int y = std::max(a.top, yt); y < a.bottom; ++y)
        for (int x = xa; x < xb; ++x) img.blend(x, y, c, kFillOpacity);
    }
    for (int b = 0; b < style.bins; ++b) {
      const double xa = lo + b * width, xb = lo + (b + 1) * width;
      if (hk[b] > 0) detail::draw_clipped(img, a, xa, hk[b], xb, hk[b], c, style.line_width);  // empty bins: no line on the axis
      const double prev = b > 0 ? hk[b - 1] : 0.0;
      detail::draw_clipped(img, a, xa, prev, xa, hk[b], c, style.line_width);
    }
    detail::draw_clipped(img, a, hi, hk.back(), hi, 0.0, c, style.line_width);
    if (!hists[k].name.empty()) names.push_back(hists[k].name), colours.push_back(c);
  }
  if (style.legend && !names.empty()) detail::draw_legend_box(img, a, names, colours);
  return img;
}

}  // namespace loom::experiments::plot
