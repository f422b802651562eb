// Per-triangle measures for the ParaView files.
#include "loom/experiments/export/face_fields.hpp"

#include "loom/physics/strain_limiting.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace loom::experiments::vtk {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Eigenvalues (larger first) of the symmetric 2x2 matrix [a b; b d], closed form.
Eigen::Vector2d symmetric_eigenvalues(double a, double b, double d) {
  const double mean = 0.5 * (a + d);
  const double radius = std::hypot(0.5 * (a - d), b);
  return {mean + radius, mean - radius};
}

// The angle at corner p between the edges to q and r, in degrees; 0 when an edge has no length.
template <class V>
double corner_deg(const V& p, const V& q, const V& r) {
  const V e1 = q - p, e2 = r - p;
  const double n1 = e1.norm(), n2 = e2.norm();
  if (!(n1 > 0) || !(n2 > 0)) return 0.0;
  const double cos_a = std::clamp(e1.dot(e2) / (n1 * n2), -1.0, 1.0);
  return std::acos(cos_a) * 180.0 / M_PI;
}

template <class V>
double smallest_corner(const V& a, const V& b, const V& c) {
  return std::min({corner_deg(a, b, c), corner_deg(b, c, a), corner_deg(c, a, b)});
}
}  // namespace

Stretches principal_stretches(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                              const Eigen::Vector2d& u0, const Eigen::Vector2d& u1, const Eigen::Vector2d& u2) {
  Eigen::Matrix2d Du;
  Du.col(0) = u1 - u0;
  Du.col(1) = u2 - u0;
  const double det = Du.determinant();
  if (!(std::abs(det) > 0) || !std::isfinite(det)) return {kNaN, kNaN};
  // The singular values of F = X Δ β with β = Du⁻¹, as strain limiting and telemetry compute them.
  Eigen::Matrix<double, 9, 1> x;
  x << x0, x1, x2;
  Eigen::Vector2d d;
  physics::principal_stretch::evaluate(x, Du.inverse(), d, nullptr);
  return {d(0), d(1)};
}

double min_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return smallest_corner(a, b, c);
}

double min_angle_deg(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return smallest_corner(a, b, c);
}

SizingMeasures sizing_measures(const Eigen::Matrix2d& M) {
  if (!M.allFinite()) return {kNaN, kNaN, kNaN};
  const Eigen::Vector2d l = symmetric_eigenvalues(M(0, 0), 0.5 * (M(0, 1) + M(1, 0)), M(1, 1));
  if (!(l(1) > 0)) return {kNaN, kNaN, kNaN};
  return {1.0 / std::sqrt(l(0)), 1.0 / std::sqrt(l(1)), std::sqrt(l(0) / l(1))};
}

}  // namespace loom::experiments::vtk
