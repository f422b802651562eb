// Augmented-Lagrangian solver with an L-BFGS inner minimiser (METHOD.md §6, supplement §1).
#include "loom/physics/constraint_solver.hpp"

#include <cmath>
#include <deque>

namespace loom::physics {

double augmented_lagrangian_value(double f, const Eigen::VectorXd& g, const Eigen::VectorXd& lambda,
                                  double mu) {
  // supplement eq. 11-14: f + (μ/2)||max(g + λ/μ, 0)||² - ||λ||²/(2μ)
  const Eigen::VectorXd gt = (g + lambda / mu).cwiseMax(0.0);
  return f + 0.5 * mu * gt.squaredNorm() - lambda.squaredNorm() / (2.0 * mu);
}

Eigen::VectorXd update_multipliers(const Eigen::VectorXd& lambda, const Eigen::VectorXd& g, double mu) {
  return (lambda + mu * g).cwiseMax(0.0);  // supplement eq. 17
}

namespace {

// L_A and its gradient ∇f + Σ_j μ g̃_j ∇g_j with g̃ = max(g + λ/μ, 0).
class AugmentedLagrangian {
 public:
  AugmentedLagrangian(const ConstrainedProblem& p, const Eigen::VectorXd& lambda, double mu)
      : p_(p), lambda_(lambda), mu_(mu) {}

  double value_and_gradient(const Eigen::VectorXd& x, Eigen::VectorXd& grad) {
    const double f = p_.objective(x, grad);
    p_.constraints(x, g_, &grads_);
    for (int j = 0; j < g_.size(); ++j) {
      const double gt = std::max(g_[j] + lambda_[j] / mu_, 0.0);
      if (gt == 0.0) continue;
      const SparseGradient& sg = grads_[j];
      for (std::size_t e = 0; e < sg.index.size(); ++e) grad[sg.index[e]] += mu_ * gt * sg.value[e];
    }
    return augmented_lagrangian_value(f, g_, lambda_, mu_);
  }

 private:
  const ConstrainedProblem& p_;
  const Eigen::VectorXd& lambda_;
  double mu_;
  Eigen::VectorXd g_;
  std::vector<SparseGradient> grads_;
};

// L-BFGS with backtracking Armijo line search; returns iterations used.
int minimise_lbfgs(AugmentedLagrangian& L, Eigen::VectorXd& x, const ConstraintSolverParams& prm) {
  Eigen::VectorXd grad(x.size()), grad_new(x.size()), x_new(x.size()), d(x.size());
  double value = L.value_and_gradient(x, grad);
  std::deque<Eigen::VectorXd> S, Y;
  std::deque<double> rho;
  int it = 0;
  for (; it < prm.inner_iterations; ++it) {
    if (grad.lpNorm<Eigen::Infinity>() <= prm.gradient_tolerance) break;
    // two-loop recursion: d = -H grad
    d = -grad;
    std::vector<double> alpha(S.size());
    for (int k = static_cast<int>(S.size()) - 1; k >= 0; --k) {
      alpha[k] = rho[k] * S[k].dot(d);
      d -= alpha[k] * Y[k];
    }
    if (!S.empty()) d *= S.back().dot(Y.back()) / Y.back().squaredNorm();
    for (std::size_t k = 0; k < S.size(); ++k) {
      const double b = rho[k] * Y[k].dot(d);
      d += (alpha[k] - b) * S[k];
    }
    double slope = grad.dot(d);
    if (!(slope < 0)) {  // not a descent direction: restart from steepest descent
      S.clear(), Y.clear(), rho.clear();
      d = -grad;
      slope = -grad.squaredNorm();
    }
    double t = 1.0;
    bool accepted = false;
    double value_new = value;
    for (int ls = 0; ls < prm.line_search_steps; ++ls, t *= 0.5) {
      x_new = x + t * d;
      value_new = L.value_and_gradient(x_new, grad_new);
      if (std::isfinite(value_new) && value_new <= value + prm.armijo * t * slope) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;  // no further decrease possible at this precision
    Eigen::VectorXd s = x_new - x, y = grad_new - grad;
    const double sy = s.dot(y);
    if (sy > 1e-300) {
      S.push_back(std::move(s)), Y.push_back(std::move(y)), rho.push_back(1.0 / sy);
      if (static_cast<int>(S.size()) > prm.lbfgs_memory) S.pop_front(), Y.pop_front(), rho.pop_front();
    }
    x.swap(x_new);
    grad.swap(grad_new);
    const double decrease = value - value_new;
    value = value_new;
    if (decrease <= 0) break;
  }
  return it;
}

void measure(const ConstrainedProblem& p, const Eigen::VectorXd& x, Eigen::VectorXd& g,
             ConstraintReport& r) {
  p.constraints(x, g, nullptr);
  r.violation = 0;
  r.worst_constraint = -1;
  for (int j = 0; j < g.size(); ++j)
    if (r.worst_constraint < 0 || g[j] > g[r.worst_constraint]) r.worst_constraint = j;
  if (r.worst_constraint >= 0) r.violation = std::max(0.0, g[r.worst_constraint]);
}

}  // namespace

ConstraintReport solve_augmented_lagrangian(const ConstrainedProblem& problem, Eigen::VectorXd& x,
                                            const ConstraintSolverParams& prm,
                                            const Eigen::VectorXd* lambda0) {
  ConstraintReport r;
  const int m = problem.num_constraints();
  Eigen::VectorXd lambda = lambda0 ? *lambda0 : Eigen::VectorXd::Zero(m);
  Eigen::VectorXd g(m);
  measure(problem, x, g, r);
  for (int outer = 0; outer < prm.outer_iterations; ++outer) {
    AugmentedLagrangian L(problem, lambda, prm.mu);
    r.inner_iterations += minimise_lbfgs(L, x, prm);
    measure(problem, x, g, r);
    lambda = update_multipliers(lambda, g, prm.mu);
    r.outer_iterations = outer + 1;
    if (r.violation <= prm.tolerance) break;
  }
  r.converged = r.violation <= prm.tolerance;
  r.multipliers = lambda;
  return r;
}

}  // namespace loom::physics
