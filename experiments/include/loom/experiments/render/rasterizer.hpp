#pragma once
// A z-buffered triangle rasteriser: flat-coloured triangles, optional wireframe edges drawn where
// the triangle is visible, depth interpolated perspective-correctly (1/z linear on screen).
#include <Eigen/Core>
#include <vector>

#include "loom/experiments/render/camera.hpp"
#include "loom/experiments/render/image.hpp"

namespace loom::experiments::render {

class Framebuffer {
 public:
  Framebuffer(int width, int height, const Colour& background);
  Image& image() { return image_; }
  const Image& image() const { return image_; }
  // 1 / view depth of the nearest surface at pixel (x,y); 0 where nothing was drawn.
  float inverse_depth(int x, int y) const { return inv_depth_[static_cast<std::size_t>(y) * image_.width() + x]; }
  float& inverse_depth(int x, int y) { return inv_depth_[static_cast<std::size_t>(y) * image_.width() + x]; }

 private:
  Image image_;
  std::vector<float> inv_depth_;
};

struct WireStyle {
  double width_px = 0.0;  // 0: no wireframe
  Colour colour{0.1, 0.1, 0.12};
  double opacity = 0.6;
};

// Rasterises the world triangle (a, b, c) with colour `fill`. Pixels whose centre lies inside
// and nearer than what is already there are written. Triangles with a vertex at or behind
// `near_depth` are skipped (the framed camera keeps every vertex in front). Returns the number
// of pixels written.
long rasterize_triangle(Framebuffer& fb, const Camera& cam, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, const Colour& fill, const WireStyle& wire = {},
                        double near_depth = 1e-6);

}  // namespace loom::experiments::render
