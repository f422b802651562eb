#pragma once
// Colouring cloth triangles by their size and anisotropy measured on the MATERIAL triangle, as in
// the paper's figures: size sqrt(2A) on a log scale from blue (large) to red (small), strongly
// anisotropic triangles pulled toward yellow.
#include <Eigen/Core>

#include "loom/experiments/render/image.hpp"

namespace loom::experiments::render {

// sqrt(2 A) of the material triangle (u0, u1, u2), in metres: the edge length of the right
// isosceles triangle of the same area.
double material_triangle_size(const Eigen::Vector2d& u0, const Eigen::Vector2d& u1, const Eigen::Vector2d& u2);

// σ1/σ2 >= 1, the ratio of the singular values of the linear map F = Dm * Dref^-1 taking the
// unit equilateral reference triangle to the material triangle (Dm, Dref: 2x2 edge matrices).
// 1 for an equilateral triangle, sqrt(3) for a right isosceles one; +inf when degenerate.
double material_triangle_anisotropy(const Eigen::Vector2d& u0, const Eigen::Vector2d& u1,
                                    const Eigen::Vector2d& u2);

struct ColourScale {
  double size_min = 0.01;  // m: sizes at or below are pure red
  double size_max = 0.2;   // m: sizes at or above are pure blue
  // Anisotropy σ1/σ2 where the yellow tint starts (right isosceles grid triangles, sqrt 3, stay
  // untinted) and where it reaches its full strength (log-linear ramp in between).
  double anisotropy_start = 2.0;
  double anisotropy_full = 5.0;
  double yellow_max = 0.85;  // strongest blend toward yellow, in [0,1]
  double saturation = 0.8;   // HSV saturation of the size hues
  double value = 0.95;       // HSV value of the size hues
};

// Position of `size` on the log scale: 0 at size_min (small, red) ... 1 at size_max (large, blue).
double size_coordinate(double size, const ColourScale& s);
// Hue ramp only: 240° (blue, t = 1) through magenta to 360° (red, t = 0).
Colour size_colour(double t, const ColourScale& s);
// Blend weight toward yellow in [0, yellow_max] for an anisotropy ratio.
double anisotropy_weight(double anisotropy, const ColourScale& s);
// The unshaded colour of a cloth triangle of this size and anisotropy.
Colour triangle_colour(double size, double anisotropy, const ColourScale& s);
Colour anisotropy_yellow();

}  // namespace loom::experiments::render
