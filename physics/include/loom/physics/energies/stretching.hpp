#pragma once
// Orthotropic StVK stretching of one triangle (METHOD.md §4, stretching):
//   F = X Δ β (3x2), E = (FᵀF - I)/2 in the warp/weft axes,
//   W = A [k0 E00² + 2 k1 E00 E11 + k2 E11² + k3 E01²] / 2.
// Local kernel: value, gradient and Hessian in the 9 coordinates (x0, x1, x2) stacked.
#include <Eigen/Core>

namespace loom::physics::stretching {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

struct Stiffness {
  double k0 = 0, k1 = 0, k2 = 0, k3 = 0;  // N/m
};

// Rest precompute: β = Dm^-1 and A = det(Dm)/2 of the material triangle (u0, u1, u2).
// Returns false (β untouched) when det(Dm) <= 0.
bool rest_data(const Eigen::Vector2d& u0, const Eigen::Vector2d& u1, const Eigen::Vector2d& u2,
               Eigen::Matrix2d& beta, double& area);

// D = [[-1,-1],[1,0],[0,1]] β (3x2): ∂F/∂x_i = D(i, :) per vertex.
Eigen::Matrix<double, 3, 2> incidence_times_beta(const Eigen::Matrix2d& beta);
// A 6x6 Hessian in the columns of F carried to the 9 vertex coordinates through D.
Mat9 hessian_to_vertices(const Eigen::Matrix<double, 6, 6>& HF, const Eigen::Matrix<double, 3, 2>& D);

// F = [x1-x0, x2-x0] β.   x: 9 stacked coordinates.
Eigen::Matrix<double, 3, 2> deformation_gradient(const Vec9& x, const Eigen::Matrix2d& beta);

double energy(const Vec9& x, const Eigen::Matrix2d& beta, double area, const Stiffness& k);
Vec9 gradient(const Vec9& x, const Eigen::Matrix2d& beta, double area, const Stiffness& k);
// Exact Hessian; with `project`, the 6x6 Hessian in F is eigen-clamped first, so the 9x9 result
// is positive semi-definite.
Mat9 hessian(const Vec9& x, const Eigen::Matrix2d& beta, double area, const Stiffness& k,
             bool project);

}  // namespace loom::physics::stretching
