#include "loom/experiments/render/rasterizer.hpp"

#include <algorithm>
#include <cmath>

namespace loom::experiments::render {

Framebuffer::Framebuffer(int width, int height, const Colour& background)
    : image_(width, height, background), inv_depth_(static_cast<std::size_t>(width) * height, 0.0f) {}

long rasterize_triangle(Framebuffer& fb, const Camera& cam, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c, const Colour& fill, const WireStyle& wire, double near_depth) {
  const Eigen::Vector3d s[3] = {cam.project(a), cam.project(b), cam.project(c)};
  for (const auto& p : s)
    if (!(p.z() > near_depth) || !p.allFinite()) return 0;
  // Edge function of edge (i, j) at q: twice the signed area of (s_i, s_j, q).
  auto edge = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q, double x, double y) {
    return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x());
  };
  const double area = edge(s[0], s[1], s[2].x(), s[2].y());
  if (area == 0.0) return 0;
  const double inv_area = 1.0 / area;
  const double len[3] = {(s[2] - s[1]).head<2>().norm(), (s[0] - s[2]).head<2>().norm(),
                         (s[1] - s[0]).head<2>().norm()};  // edge opposite vertex i
  const double inv_z[3] = {1.0 / s[0].z(), 1.0 / s[1].z(), 1.0 / s[2].z()};
  const Image& img = fb.image();
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({s[0].x(), s[1].x(), s[2].x()}))));
  const int x1 = std::min(img.width() - 1, static_cast<int>(std::ceil(std::max({s[0].x(), s[1].x(), s[2].x()}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({s[0].y(), s[1].y(), s[2].y()}))));
  const int y1 = std::min(img.height() - 1, static_cast<int>(std::ceil(std::max({s[0].y(), s[1].y(), s[2].y()}))));
  long written = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      // Barycentric weights: w_i is the edge function of the edge opposite vertex i.
      const double e0 = edge(s[1], s[2], px, py), e1 = edge(s[2], s[0], px, py), e2 = edge(s[0], s[1], px, py);
      const double w0 = e0 * inv_area, w1 = e1 * inv_area, w2 = e2 * inv_area;
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      const float iz = static_cast<float>(w0 * inv_z[0] + w1 * inv_z[1] + w2 * inv_z[2]);
      float& depth = fb.inverse_depth(x, y);
      if (!(iz > depth)) continue;
      depth = iz;
      Colour col = fill;
      if (wire.width_px > 0) {
        // Screen distance to the nearest edge: |edge function| / edge length.
        const double d = std::min({std::abs(e0) / len[0], std::abs(e1) / len[1], std::abs(e2) / len[2]});
        const double cover = std::clamp(0.5 * wire.width_px + 0.5 - d, 0.0, 1.0);
        if (cover > 0) col = lerp(col, wire.colour, wire.opacity * cover);
      }
      fb.image().set(x, y, col);
      ++written;
    }
  return written;
}

}  // namespace loom::experiments::render
