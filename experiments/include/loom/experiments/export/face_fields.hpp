#pragma once
// Per-triangle measures written to ParaView files (`loom run --vtk`, `loom export --vtk`):
// principal stretches of the deformation gradient, smallest corner angle, and the edge lengths and
// anisotropy a sizing tensor asks for. Degenerate input gives NaN, never a throw. CGAL-free header.
#include <Eigen/Core>

namespace loom::experiments::vtk {

// Singular values of F = Dx * Du^-1 (world edge matrix 3x2 over material edge matrix 2x2) of the
// triangle with world corners x0..x2 and material corners u0..u2: max >= min >= 0; 1 and 1 at rest.
struct Stretches {
  double max = 1, min = 1;
};
Stretches principal_stretches(const Eigen::Vector3d& x0, const Eigen::Vector3d& x1, const Eigen::Vector3d& x2,
                              const Eigen::Vector2d& u0, const Eigen::Vector2d& u1, const Eigen::Vector2d& u2);

// The smallest interior angle of a triangle, in degrees (60 for an equilateral one, 0 when two
// corners coincide).
double min_angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);
double min_angle_deg(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

// What a symmetric sizing tensor M (m^-2, METHOD.md §2) asks for: edges of length 1/sqrt(λ) along
// its eigenvectors, so length_min = 1/sqrt(λmax), length_max = 1/sqrt(λmin) (m) and
// anisotropy = sqrt(λmax/λmin) >= 1. NaN for a tensor that is not positive definite.
struct SizingMeasures {
  double length_min = 0, length_max = 0, anisotropy = 0;
};
SizingMeasures sizing_measures(const Eigen::Matrix2d& M);

}  // namespace loom::experiments::vtk
