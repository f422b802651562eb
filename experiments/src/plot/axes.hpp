#pragma once
// Internal: the frame shared by line plots and histograms (margins, data-to-pixel mapping,
// axes with ticks and labels, title, legend box, segment clipping).
#include <string>
#include <vector>

#include "loom/experiments/plot/plot.hpp"

namespace loom::experiments::plot::detail {

struct Axes {
  int left = 0, top = 0, right = 0, bottom = 0;  // plot area in pixels, [left, right] x [top, bottom]
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;         // data range shown
  int text_scale = 1;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

// Sizes the plot area inside the image, rounds the ranges outward to ticks, draws the grid,
// the axes, tick labels, axis labels and title. Returns the mapping.
Axes draw_axes(Image& img, double x0, double x1, double y0, double y1, const PlotStyle& style);
// Draws the segment clipped to the plot area.
void draw_clipped(Image& img, const Axes& a, double xa, double ya, double xb, double yb, const Colour& c, double w);
// Legend box at the top right of the plot area: a swatch and a name per entry.
void draw_legend_box(Image& img, const Axes& a, const std::vector<std::string>& names, const std::vector<Colour>& colours);

}  // namespace loom::experiments::plot::detail
