#pragma once
// Strain limiting (METHOD.md §7, supplement §2): keep every principal stretch d_k of every face
// (the singular values of F = X Δ β) within [σ_min, σ_max], weighted by √A, moving the vertices
// as little as possible in the mass-weighted norm, by the augmented-Lagrangian solver.
#include <Eigen/Core>

#include "loom/physics/constraint_solver.hpp"
#include "loom/physics/state.hpp"

namespace loom::physics {

namespace principal_stretch {
// Singular values d (d_0 >= d_1) of F = X Δ β for a triangle with 9 stacked coordinates, and
// their gradients grad.col(k) = ∇_x d_k (9 entries) from supplement eq. 27:
//   ∇_{x_j} d_k = (Δ_{j·} β V_{·k}) U_{·k}.
void evaluate(const Eigen::Matrix<double, 9, 1>& x, const Eigen::Matrix2d& beta, Eigen::Vector2d& d,
              Eigen::Matrix<double, 9, 2>* grad);
}  // namespace principal_stretch

// The constrained problem over all 3n coordinates:
//   f(x) = Σ_i (m_i / m̄) |x_i - x̃_i|² / 2  (free vertices only; pinned ones are fixed),
//   per face f and k = 0, 1:  √A_f (d_k - σ_max) <= 0  and  √A_f (σ_min - d_k) <= 0,
// constraints numbered 4 f + 2 k + {0: upper, 1: lower}.
class StrainLimitProblem : public ConstrainedProblem {
 public:
  StrainLimitProblem(const State& state, const MatX3& x_target, double sigma_min, double sigma_max);
  int num_variables() const override { return 3 * state_.num_vertices(); }
  int num_constraints() const override { return 4 * state_.num_faces(); }
  double objective(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const override;
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g,
                   std::vector<SparseGradient>* gradients) const override;

 private:
  const State& state_;
  Eigen::VectorXd target_;   // 3n x̃ flattened
  Eigen::VectorXd weight_;   // n: m_i / m̄, 0 for pinned vertices
  double sigma_min_, sigma_max_;
};

// Projects state.x onto the strain limits of its material (METHOD.md §4 step 4) and returns the
// solver report; velocities are corrected by Δx / dt. Returns an empty converged report when the
// material has no limits.
ConstraintReport limit_strain(State& state, double dt, const ConstraintSolverParams& params);

// Largest and smallest principal stretch over all faces (diagnostics and tests).
Eigen::Vector2d principal_stretch_range(const State& state);
// The largest principal stretch of every face, in face order (telemetry percentiles).
std::vector<double> largest_principal_stretches(const State& state);

}  // namespace loom::physics
