#include "loom/experiments/render/montage.hpp"

#include <cmath>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/font.hpp"
#include "loom/experiments/render/legend.hpp"

namespace loom::experiments::render {

MontageLayout montage_layout(int n, int tile_w, int tile_h, int legend_w) {
  MontageLayout l;
  if (n <= 0) return l;
  l.cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  l.rows = (n + l.cols - 1) / l.cols;
  l.width = l.cols * tile_w + legend_w;
  l.height = l.rows * tile_h;
  return l;
}

Image make_montage(const std::vector<Image>& tiles, const std::vector<std::string>& labels, const MontageLegend& legend) {
  if (tiles.empty()) throw Error("montage: no frames");
  if (!labels.empty() && labels.size() != tiles.size())
    throw Error("montage: " + std::to_string(labels.size()) + " labels for " + std::to_string(tiles.size()) + " frames");
  const int tw = tiles[0].width(), th = tiles[0].height();
  for (std::size_t i = 1; i < tiles.size(); ++i)
    if (tiles[i].width() != tw || tiles[i].height() != th)
      throw Error("montage: frame " + std::to_string(i) + " is " + std::to_string(tiles[i].width()) + "x" +
                  std::to_string(tiles[i].height()) + ", expected " + std::to_string(tw) + "x" + std::to_string(th));
  const MontageLayout l = montage_layout(static_cast<int>(tiles.size()), tw, th, legend.width);
  Image out(l.width, l.height, {1, 1, 1});
  const Colour rule{0.8, 0.8, 0.8}, ink{0.1, 0.1, 0.1};
  const int ts = std::max(1, th / 900 + 1);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int x = static_cast<int>(i % l.cols) * tw, y = static_cast<int>(i / l.cols) * th;
    blit(out, tiles[i], x, y);
    stroke_rect(out, x, y, tw, th, rule);
    if (!labels.empty()) draw_text(out, x + 6 * ts, y + 6 * ts, labels[i], ink, ts);
  }
  if (legend.width > 0) {
    const int lx = l.cols * tw;
    fill_rect(out, lx, 0, 1, l.height, rule);
    draw_legend(out, lx + 1, 0, legend.width - 1, l.height, legend.colours, legend.obstacles, legend.obstacle_colour,
                std::max(1, l.height / 900 + 1));
  }
  return out;
}

}  // namespace loom::experiments::render
