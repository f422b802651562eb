#pragma once
// A small plotting module writing images: line plots of several series and overlaid histograms,
// each with axes, ticks, tick labels, axis labels, a title and a legend. Plain vectors in, an
// Image out (write it with render::write_png). Used by `loom render` and `loom study`.
#include <optional>
#include <string>
#include <vector>

#include "loom/experiments/render/image.hpp"

namespace loom::experiments::plot {

using render::Colour;
using render::Image;

struct Series {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite points break the line
};

struct PlotStyle {
  int width = 800;  // pixels
  int height = 500;
  std::string title, x_label, y_label;
  bool y_from_zero = true;  // include 0 in the y range
  bool legend = true;       // a box naming every series (when any has a name)
  double line_width = 2.0;  // pixels
};

// Throws loom::Error for no series, mismatched x/y lengths or no finite point at all.
Image line_plot(const std::vector<Series>& series, const PlotStyle& style);

struct Histogram {
  std::string name;
  std::vector<double> values;  // non-finite values are ignored
};

struct HistogramStyle : PlotStyle {
  int bins = 30;
  std::optional<double> lo, hi;  // value range; default: over all finite values
  bool share = true;             // y as the percentage of each series' values, else counts
};

// Step outlines with a light fill, one per series, on shared bins; values outside [lo, hi]
// fall in the end bins. Throws loom::Error for no series, no finite value or bins < 1.
Image histogram_plot(const std::vector<Histogram>& hists, const HistogramStyle& style);

// About `target` round tick values (1, 2, 5 x 10^k steps) covering [lo, hi], ascending.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// A tick label with as many decimals as the step needs ("0.25", "1500", "2e+06").
std::string format_tick(double value, double step);
// Distinct colours for series 0, 1, 2, ... (cycling after 12).
Colour series_colour(int i);

}  // namespace loom::experiments::plot
