#pragma once
// Renders one frame of a run: the cloth shaded (Lambert + ambient) and coloured per triangle by
// its material size and anisotropy, obstacles grey, optional wireframe, optional legend and label.
#include <string>
#include <vector>

#include "loom/core/soup.hpp"
#include "loom/experiments/render/camera.hpp"
#include "loom/experiments/render/image.hpp"
#include "loom/experiments/render/rasterizer.hpp"
#include "loom/experiments/render/triangle_colour.hpp"

namespace loom::experiments::render {

// One frame's geometry: the cloth (world x, material u, triangles) and the obstacles (world x,
// triangles; their u is unused).
struct FrameGeometry {
  int frame = -1;
  core::TriangleSoup cloth;
  std::vector<core::TriangleSoup> obstacles;
};

struct RenderParams {
  int width = 800;       // output pixels, legend included
  int height = 600;
  int supersample = 2;   // render at this multiple and box-filter down (antialiasing)
  CameraParams camera;
  double ambient = 0.35;  // shade = ambient + diffuse |n . l|, two-sided
  double diffuse = 0.65;
  // Direction toward the light in camera axes (right, up, toward the eye): a headlight raised
  // a little above and to the right of the eye, so surfaces facing the viewer are bright.
  Eigen::Vector3d light_in_camera = Eigen::Vector3d(0.2, 0.35, 1.0);
  Colour background{1.0, 1.0, 1.0};
  Colour obstacle{0.62, 0.62, 0.64};
  bool wireframe = false;
  WireStyle wire{1.0, {0.08, 0.08, 0.1}, 0.55};  // width in output pixels
  bool legend = true;
  int legend_width = 140;  // output pixels at text scale 1 (scaled with the text)
  std::string label;       // drawn at the top left when not empty
  ColourScale colours;
};

// Bounds of every cloth and obstacle vertex of the frame.
Bounds frame_bounds(const FrameGeometry& g);

// Text scale for labels and legends of an image of this height (1 below 900 px, then 2, ...).
int text_scale_for(int height);
// Legend panel width in output pixels for these parameters (0 without legend).
int legend_panel_width(const RenderParams& p);

// Renders the frame with the camera framed on `framing` (use the bounds over all frames of a
// sequence so it does not jump). Throws loom::Error for bad sizes or empty framing bounds.
Image render_frame(const FrameGeometry& g, const Bounds& framing, const RenderParams& p);

// The unshaded colour of every cloth triangle (as used by render_frame), in triangle order.
std::vector<Colour> cloth_triangle_colours(const core::TriangleSoup& cloth, const ColourScale& s);

// [min, max] of the material sizes sqrt(2A) over all cloth triangles of the frames.
std::pair<double, double> material_size_range(const std::vector<FrameGeometry>& frames);

}  // namespace loom::experiments::render
