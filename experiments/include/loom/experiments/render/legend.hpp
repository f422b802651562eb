#pragma once
// The colour legend of cloth renders: a log-scale size bar (blue large ... red small) with
// labelled ticks, a swatch for strongly anisotropic triangles and one for obstacles.
#include <string>
#include <vector>

#include "loom/experiments/render/image.hpp"
#include "loom/experiments/render/triangle_colour.hpp"

namespace loom::experiments::render {

// "5 mm", "2.5 cm", "20 cm", "1.2 m": a length in metres with a readable unit.
std::string format_length(double metres);

// Tick sizes for the bar: 1-2-5 multiples of powers of ten inside [size_min, size_max], plus
// both ends; ascending, with values too close on the log scale to the ends removed.
std::vector<double> legend_ticks(const ColourScale& s);

// Draws the legend inside the panel [x, x+w) x [y, y+h) of `img` (scaled text when `scale` > 1).
void draw_legend(Image& img, int x, int y, int w, int h, const ColourScale& s, bool with_obstacles,
                 const Colour& obstacle_colour, int scale = 1);

}  // namespace loom::experiments::render
