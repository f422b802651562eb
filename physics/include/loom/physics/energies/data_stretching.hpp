#pragma once
// Stretching of one triangle with the data-driven stiffness K(G) (ARCSIM_FORMAT.md §8.3):
//   F = X Δ β (3x2), G = (FᵀF - I)/2,
//   E = (A/2) [k0 G00² + 2 k1 G00 G11 + k2 G11² + 2 k3 G01²],  (k0, k1, k2, k3) = K(G).
// (Loom's orthotropic kernel, stretching.hpp, is the same energy with its k3 = 2 K3 and K constant.)
//
// Two forces:
// - exact (Material::stiffness_derivative true): the gradient of E including the dK/dG terms, so
//   the force is conservative. K is continuous (piecewise trilinear in G00, G11, |G01|), hence so
//   are E and its gradient's K terms; the gradient is smooth inside a lookup cell and jumps across
//   cell faces (dK/dG is discontinuous there) and across G01 = 0 (K depends on |G01|). The exact
//   Hessian within a cell includes dK/dG and the mixed second derivatives of the trilinear blend;
//   it is projected onto the PSD cone in the 6 coordinates of F when asked.
// - frozen (false): ARCSim's force, K treated as constant, with ARCSim's Jacobian (§8.3: G⁺ in the
//   geometric terms, G01 ∇²G01 dropped), optionally projected the same way.
// Coordinates: 9 stacked (x0, x1, x2); β = Dm⁻¹ and A from stretching::rest_data.
#include <Eigen/Core>

#include "loom/physics/materials/data_material.hpp"

namespace loom::physics::data_stretching {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// G = (G00, G11, G01) of the triangle.
Eigen::Vector3d green_strain(const Vec9& x, const Eigen::Matrix2d& beta);

double energy(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m);
// Exact gradient ∂E/∂x (with dK/dG).
Vec9 gradient(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m);
// Exact Hessian inside a lookup cell; with `project` the 6x6 Hessian in F is eigen-clamped first.
Mat9 hessian(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m, bool project);

// ARCSim's force with K frozen at K(G): minus this is f of §8.3.
Vec9 frozen_gradient(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m);
// ARCSim's stiffness matrix -J of §8.3 (K frozen, G⁺, no G01 ∇²G01); `project` as above.
Mat9 frozen_hessian(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m, bool project);

}  // namespace loom::physics::data_stretching
