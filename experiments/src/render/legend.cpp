#include "loom/experiments/render/legend.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "loom/experiments/render/font.hpp"

namespace loom::experiments::render {

std::string format_length(double m) {
  char buf[32];
  if (m < 0.01)
    std::snprintf(buf, sizeof buf, "%.2g mm", m * 1000.0);
  else if (m < 1.0)
    std::snprintf(buf, sizeof buf, "%.2g cm", m * 100.0);
  else
    std::snprintf(buf, sizeof buf, "%.2g m", m);
  return buf;
}

std::vector<double> legend_ticks(const ColourScale& s) {
  std::vector<double> ticks = {s.size_min};
  if (!(s.size_max > s.size_min)) return ticks;
  const double span = std::log(s.size_max) - std::log(s.size_min);
  const double min_gap = 0.08 * span;  // on the log scale, as a share of the bar
  for (int e = static_cast<int>(std::floor(std::log10(s.size_min))) - 1; e <= std::log10(s.size_max) + 1; ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v <= s.size_min || v >= s.size_max) continue;
      if (std::log(v) - std::log(s.size_min) < min_gap || std::log(s.size_max) - std::log(v) < min_gap) continue;
      ticks.push_back(v);
    }
  ticks.push_back(s.size_max);
  std::sort(ticks.begin(), ticks.end());
  return ticks;
}

void draw_legend(Image& img, int x, int y, int w, int h, const ColourScale& s, bool with_obstacles,
                 const Colour& obstacle_colour, int scale) {
  const Colour ink{0.1, 0.1, 0.1};
  const int pad = 8 * scale, line = 11 * scale;
  int cy = y + pad;
  draw_text(img, x + pad, cy, "triangle size", ink, scale);
  cy += line;
  draw_text(img, x + pad, cy, "(material)", {0.35, 0.35, 0.35}, scale);
  cy += line + 4 * scale;
  // Bar: top is large (blue), bottom is small (red).
  const int bar_w = 16 * scale;
  const int swatch_rows = with_obstacles ? 5 : 3;
  const int bar_h = std::max(20 * scale, h - (cy - y) - swatch_rows * line - 2 * pad);
  const int bx = x + pad, by = cy;
  for (int j = 0; j < bar_h; ++j) {
    const double t = 1.0 - (j + 0.5) / bar_h;
    fill_rect(img, bx, by + j, bar_w, 1, size_colour(t, s));
  }
  stroke_rect(img, bx, by, bar_w, bar_h, ink);
  for (double v : legend_ticks(s)) {
    const int ty = by + static_cast<int>(std::lround((1.0 - size_coordinate(v, s)) * (bar_h - 1)));
    fill_rect(img, bx + bar_w, ty, 4 * scale, std::max(1, scale), ink);
    draw_text(img, bx + bar_w + 6 * scale, ty - text_height(scale) / 2, format_length(v), ink, scale);
  }
  cy = by + bar_h + pad;
  // Anisotropy swatch: the mid-size colour fully tinted.
  const Colour mid = size_colour(0.5, s);
  const int sw = 12 * scale;
  fill_rect(img, bx, cy, sw / 2, sw, mid);
  fill_rect(img, bx + sw / 2, cy, sw - sw / 2, sw, lerp(mid, anisotropy_yellow(), s.yellow_max));
  stroke_rect(img, bx, cy, sw, sw, ink);
  draw_text(img, bx + sw + 5 * scale, cy + (sw - text_height(scale)) / 2, "anisotropic", ink, scale);
  cy += line + 2 * scale;
  char buf[48];
  std::snprintf(buf, sizeof buf, "(s1/s2 %.3g -> %.3g)", s.anisotropy_start, s.anisotropy_full);  // tint ramp
  draw_text(img, bx + sw + 5 * scale, cy, buf, {0.35, 0.35, 0.35}, scale);
  cy += line + 4 * scale;
  if (with_obstacles) {
    fill_rect(img, bx, cy, sw, sw, obstacle_colour);
    stroke_rect(img, bx, cy, sw, sw, ink);
    draw_text(img, bx + sw + 5 * scale, cy + (sw - text_height(scale)) / 2, "obstacle", ink, scale);
  }
  (void)w;
}

}  // namespace loom::experiments::render
