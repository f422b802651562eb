#include "loom/experiments/render/triangle_colour.hpp"

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace loom::experiments::render {

double material_triangle_size(const Eigen::Vector2d& u0, const Eigen::Vector2d& u1, const Eigen::Vector2d& u2) {
  const Eigen::Vector2d a = u1 - u0, b = u2 - u0;
  const double twice_area = std::abs(a.x() * b.y() - a.y() * b.x());
  return std::sqrt(twice_area);
}

double material_triangle_anisotropy(const Eigen::Vector2d& u0, const Eigen::Vector2d& u1,
                                    const Eigen::Vector2d& u2) {
  Eigen::Matrix2d Dm, Dref;
  Dm.col(0) = u1 - u0;
  Dm.col(1) = u2 - u0;
  Dref << 1.0, 0.5, 0.0, std::sqrt(3.0) / 2.0;  // unit equilateral reference triangle
  const Eigen::Matrix2d F = Dm * Dref.inverse();
  const Eigen::Vector2d sigma = Eigen::JacobiSVD<Eigen::Matrix2d>(F).singularValues();  // σ1 >= σ2
  if (!(sigma(1) > 0.0)) return std::numeric_limits<double>::infinity();
  return sigma(0) / sigma(1);
}

double size_coordinate(double size, const ColourScale& s) {
  if (!(size > 0.0)) return 0.0;
  const double lo = std::log(s.size_min), hi = std::log(s.size_max);
  if (!(hi > lo)) return size >= s.size_max ? 1.0 : 0.0;
  return std::clamp((std::log(size) - lo) / (hi - lo), 0.0, 1.0);
}

namespace {
Colour hsv(double hue_deg, double sat, double val) {
  const double h = std::fmod(hue_deg, 360.0) / 60.0;
  const int sector = static_cast<int>(std::floor(h)) % 6;
  const double f = h - std::floor(h);
  const double p = val * (1 - sat), q = val * (1 - sat * f), t = val * (1 - sat * (1 - f));
  switch (sector) {
    case 0: return {val, t, p};
    case 1: return {q, val, p};
    case 2: return {p, val, t};
    case 3: return {p, q, val};
    case 4: return {t, p, val};
    default: return {val, p, q};
  }
}
}  // namespace

Colour size_colour(double t, const ColourScale& s) {
  t = std::clamp(t, 0.0, 1.0);
  // 360° - 120° t: red (small) at t = 0 through magenta to blue (large) at t = 1; along this
  // path red never decreases and blue never increases as the triangle gets smaller.
  return hsv(360.0 - 120.0 * t - 1e-9, s.saturation, s.value);
}

Colour anisotropy_yellow() { return {1.0, 0.88, 0.1}; }

double anisotropy_weight(double anisotropy, const ColourScale& s) {
  if (!(anisotropy > s.anisotropy_start)) return 0.0;
  if (!(s.anisotropy_full > s.anisotropy_start)) return s.yellow_max;
  const double r = (std::log(anisotropy) - std::log(s.anisotropy_start)) /
                   (std::log(s.anisotropy_full) - std::log(s.anisotropy_start));
  return s.yellow_max * std::clamp(r, 0.0, 1.0);
}

Colour triangle_colour(double size, double anisotropy, const ColourScale& s) {
  return lerp(size_colour(size_coordinate(size, s), s), anisotropy_yellow(), anisotropy_weight(anisotropy, s));
}

}  // namespace loom::experiments::render
