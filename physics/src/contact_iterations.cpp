// Contact iterations of the implicit step (IntegratorParams::contact_iterations).
//
// The step's linear system A Δv = b linearises every force at the start of the step. For the
// repulsion penalties (cubic in the violation) and friction (whose coefficient depends on the
// normal force and the slip) that tangent is poor exactly when contact matters: an obstacle
// moving about the repulsion distance per step makes the predicted violation deep, the tangent
// under-predicts the push (the cloth falls behind into the obstacle), and the normal force of
// friction is the penalty's at that deep violation, far above the force the step transmits. The
// chord (simplified Newton) iteration
//   Δv <- Δv - A⁻¹ R(Δv),   R(Δv) = (A Δv - b) + dt (f_model(Δv) - f_contact(Δv)),
// with f_model the contact forces as A and b model them (their own assembly, b_c - A_c Δv = dt
// f_model) and f_contact the exact penalties and friction at x + dt (v + Δv), reuses the step's
// factorisation: each iteration costs a force evaluation and a solve with the factors.
#include <algorithm>
#include <cmath>

#include "loom/core/errors.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/sparse_product.hpp"

namespace loom::physics {

void Integrator::iterate_contact(const State& state, const StepInputs& in, const AssemblyOptions& opt,
                                 const Eigen::VectorXd& rhs, const std::vector<std::uint8_t>& fixed, Eigen::VectorXd& dv,
                                 StepReport& rep) {
  if (params_.contact_iterations <= 0 || in.forces.repulsion_pairs.empty()) return;
  const double dt = in.dt;
  const int n = state.num_vertices();
  // The contact part of A and b, assembled alone with the step's scales.
  AssemblyOptions oc = opt;
  oc.terms = EnergyTerms{false, false, false, false, false, true, true};
  oc.mass_scale = 0.0;
  AssemblyResult model;
  // the step matrix's pattern, slots and corners, copied rather than built again after a remesh
  if (!contact_matrix_.matches(state)) contact_matrix_ = matrix_;
  assemble(state, in.forces, oc, &contact_matrix_, model);
  if (model.active_repulsion_pairs == 0) return;  // no pair can act: the step is exact already
  const Eigen::VectorXd b_c = dt * (model.force - model.hv);
  const Eigen::SparseMatrix<double>& A = matrix_.matrix();
  const Eigen::SparseMatrix<double>& A_c = contact_matrix_.matrix();
  // The exact contact forces at an iterate: the penalties at its positions, friction with its
  // velocities and the normal force at its positions (the obstacle at the end of the step).
  AssemblyOptions exact;  // at the iterate's own positions (no predictor)
  exact.terms = oc.terms;
  exact.friction_dt = dt;
  // R(Δv) with pinned rows zeroed, and its size ||M⁻¹ R||∞ (m/s).
  State trial = state;
  auto residual = [&](const Eigen::VectorXd& u, int it, Eigen::VectorXd& r) {
    for (int i = 0; i < n; ++i) {
      trial.v.row(i) = state.v.row(i) + u.segment<3>(3 * i).transpose();
      trial.x.row(i) = state.x.row(i) + dt * trial.v.row(i);
    }
    AssemblyResult f;
    try {
      assemble(trial, in.forces, exact, nullptr, f);
    } catch (const SolverError& e) {
      throw SolverError("step " + std::to_string(in.step_index) + ": contact iteration " + std::to_string(it) + ": " +
                        e.what());
    }
    r = symmetric_times(A, u) - rhs + (b_c - symmetric_times(A_c, u)) - dt * f.force;
    double size = 0;
    for (int i = 0; i < n; ++i) {
      if (fixed[i] || !(state.mass[i] > 0)) {
        r.segment<3>(3 * i).setZero();  // prescribed: their rows are the identity
        continue;
      }
      size = std::max(size, r.segment<3>(3 * i).lpNorm<Eigen::Infinity>() / state.mass[i]);
    }
    return size;
  };
  // Chord steps are accepted while they shrink the residual: the chord matrix is the step's,
  // and a pair that is inactive at the predictor but active at an iterate has no stiffness in
  // it, so a step can overshoot; a rejected step ends the iterations with the best iterate, so
  // they never do worse than the linearised step.
  const double range = in.forces.penalty_range();
  auto max_vertex_norm = [&](const Eigen::VectorXd& u) {
    double m = 0;
    for (int i = 0; i < n; ++i) m = std::max(m, u.segment<3>(3 * i).norm());
    return m;
  };
  Eigen::VectorXd r;
  double size = residual(dv, 0, r);
  for (int it = 1; it <= params_.contact_iterations; ++it) {
    const Eigen::VectorXd delta = solve_again(state, in, r);
    if (!delta.allFinite()) break;
    // Trust region: the iteration corrects forces that act within the penalty's range d, so a
    // correction moving a vertex by more than contact_trust_region x d in one iteration has left
    // the range where the chord model means anything (a soft mode of the chord matrix excited by
    // a large residual); the iterations end with the best iterate so far.
    if (dt * max_vertex_norm(delta) > params_.contact_trust_region * range) break;
    const Eigen::VectorXd candidate = dv - delta;
    Eigen::VectorXd r_next;
    const double size_next = residual(candidate, it, r_next);
    if (!(size_next < size)) break;
    dv = candidate;
    r.swap(r_next);
    size = size_next;
    rep.contact_iterations = it;
    rep.contact_correction = delta.lpNorm<Eigen::Infinity>();
    if (rep.contact_correction <= params_.contact_tolerance) break;
  }
}

}  // namespace loom::physics
