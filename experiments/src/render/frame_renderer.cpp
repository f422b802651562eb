#include "loom/experiments/render/frame_renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/font.hpp"
#include "loom/experiments/render/legend.hpp"

namespace loom::experiments::render {

Bounds frame_bounds(const FrameGeometry& g) {
  Bounds b;
  for (const auto& p : g.cloth.x) b.add(p);
  for (const auto& o : g.obstacles)
    for (const auto& p : o.x) b.add(p);
  return b;
}

int text_scale_for(int height) { return std::max(1, height / 900 + 1); }

int legend_panel_width(const RenderParams& p) {
  return p.legend ? p.legend_width * text_scale_for(p.height) : 0;
}

std::vector<Colour> cloth_triangle_colours(const core::TriangleSoup& cloth, const ColourScale& s) {
  std::vector<Colour> out;
  out.reserve(cloth.tris.size());
  for (const auto& t : cloth.tris) {
    const auto &u0 = cloth.u[t[0]], &u1 = cloth.u[t[1]], &u2 = cloth.u[t[2]];
    out.push_back(triangle_colour(material_triangle_size(u0, u1, u2), material_triangle_anisotropy(u0, u1, u2), s));
  }
  return out;
}

std::pair<double, double> material_size_range(const std::vector<FrameGeometry>& frames) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& f : frames)
    for (const auto& t : f.cloth.tris) {
      const double s = material_triangle_size(f.cloth.u[t[0]], f.cloth.u[t[1]], f.cloth.u[t[2]]);
      if (s > 0) lo = std::min(lo, s), hi = std::max(hi, s);
    }
  if (!(hi > 0)) return {0.0, 0.0};
  return {lo, hi};
}

Image render_frame(const FrameGeometry& g, const Bounds& framing, const RenderParams& p) {
  if (p.supersample < 1 || p.supersample > 4) throw Error("render: supersample must be 1..4");
  const int legend_w = legend_panel_width(p);
  const int view_w = p.width - legend_w;
  if (view_w < 16 || p.height < 16)
    throw Error("render: image " + std::to_string(p.width) + "x" + std::to_string(p.height) +
                " is too small" + (legend_w ? " for the legend (" + std::to_string(legend_w) + " px)" : ""));
  const int ss = p.supersample;
  Framebuffer fb(view_w * ss, p.height * ss, p.background);
  const Camera cam = frame_camera(framing, p.camera, view_w * ss, p.height * ss);
  const Eigen::Vector3d& l = p.light_in_camera;
  const Eigen::Vector3d light = (l.x() * cam.right + l.y() * cam.up - l.z() * cam.forward).normalized();
  auto shade = [&](const Colour& base, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    const double lambert = len > 0 ? std::abs(n.dot(light)) / len : 0.0;
    const double k = p.ambient + p.diffuse * lambert;
    return Colour{base.r * k, base.g * k, base.b * k};
  };
  for (const auto& o : g.obstacles)
    for (const auto& t : o.tris)
      rasterize_triangle(fb, cam, o.x[t[0]], o.x[t[1]], o.x[t[2]], shade(p.obstacle, o.x[t[0]], o.x[t[1]], o.x[t[2]]));
  WireStyle wire = p.wire;
  wire.width_px = p.wireframe ? p.wire.width_px * ss : 0.0;
  const std::vector<Colour> colours = cloth_triangle_colours(g.cloth, p.colours);
  for (std::size_t i = 0; i < g.cloth.tris.size(); ++i) {
    const auto& t = g.cloth.tris[i];
    const auto &a = g.cloth.x[t[0]], &b = g.cloth.x[t[1]], &c = g.cloth.x[t[2]];
    rasterize_triangle(fb, cam, a, b, c, shade(colours[i], a, b, c), wire);
  }
  Image out(p.width, p.height, p.background);
  blit(out, downsample(fb.image(), ss), 0, 0);
  const int ts = text_scale_for(p.height);
  if (legend_w > 0) {
    fill_rect(out, view_w, 0, 1, p.height, {0.8, 0.8, 0.8});
    draw_legend(out, view_w + 1, 0, legend_w - 1, p.height, p.colours, !g.obstacles.empty(), p.obstacle, ts);
  }
  if (!p.label.empty()) draw_text(out, 8 * ts, 8 * ts, p.label, {0.1, 0.1, 0.1}, ts);
  return out;
}

}  // namespace loom::experiments::render
