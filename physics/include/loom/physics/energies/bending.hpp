#pragma once
// Dihedral-angle bending of one hinge (METHOD.md §4, bending):
//   W = k_b |e|² / (2 (A1 + A2)) · (θ - θ̄)² / 4 = k_b w (θ - θ̄)² / 4,  w = hinge weight.
// Coordinates: 12 stacked (p0, p1, pa, pb): edge p0-p1, `a` opposite in the face where the edge
// runs p0 -> p1, `b` in the other face. θ is the signed angle between the face normals
// nA ∝ (p1-p0) × (pa-p0) and nB ∝ (pb-p0) × (p1-p0) about the edge; 0 when flat.
#include <Eigen/Core>

namespace loom::physics::bending {

using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

// Signed dihedral angle θ in (-π, π].
double dihedral_angle(const Vec12& x);
// ∂θ/∂x from the closed-form formulas of Bridson, Marino and Fedkiw 2003.
Vec12 angle_gradient(const Vec12& x);

double energy(const Vec12& x, double rest_angle, double weight, double k_bending);
Vec12 gradient(const Vec12& x, double rest_angle, double weight, double k_bending);
// Gauss-Newton Hessian k_b w/2 ∇θ ∇θᵀ: positive semi-definite by construction, and exact at
// θ = θ̄ (the dropped term k_b w/2 (θ - θ̄) ∇²θ vanishes there).
Mat12 hessian(const Vec12& x, double rest_angle, double weight, double k_bending);

}  // namespace loom::physics::bending
