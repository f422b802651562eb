#pragma once
// A montage: frames in a grid (row-major, in the order given), each labelled, with one legend
// panel on the right.
#include <string>
#include <vector>

#include "loom/experiments/render/image.hpp"
#include "loom/experiments/render/triangle_colour.hpp"

namespace loom::experiments::render {

struct MontageLayout {
  int cols = 0, rows = 0;
  int width = 0, height = 0;  // pixels, legend panel included
};

// cols = ceil(sqrt(n)), rows = ceil(n / cols); width = cols * tile_w + legend_w, height = rows * tile_h.
MontageLayout montage_layout(int n, int tile_w, int tile_h, int legend_w);

struct MontageLegend {
  int width = 0;  // 0: none
  ColourScale colours;
  bool obstacles = false;
  Colour obstacle_colour{0.62, 0.62, 0.64};
};

// All tiles must have the same size; labels (same count as tiles, or empty) are drawn at each
// tile's top left. Throws loom::Error for no tiles or mismatched sizes.
Image make_montage(const std::vector<Image>& tiles, const std::vector<std::string>& labels, const MontageLegend& legend);

}  // namespace loom::experiments::render
