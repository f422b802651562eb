#pragma once
// The generic augmented-Lagrangian solver of METHOD.md §6 / supplement §1:
//   min f(x)  subject to  g_j(x) <= 0,
//   L_A(x; λ, μ) = f(x) + (μ/2) ||max(g(x) + λ/μ, 0)||² - ||λ||²/(2μ)     (supplement eq. 11-14)
// minimised over x by L-BFGS with a backtracking (Armijo) line search, warm-started, then
//   λ <- max(λ + μ g(x), 0)                                               (supplement eq. 17)
// until max_j g_j(x) <= tolerance or the outer budget is spent. Impact zones, strain limiting
// and post-remesh separation are all instances of ConstrainedProblem.
#include <Eigen/Core>
#include <vector>

#include "loom/physics/params.hpp"

namespace loom::physics {

// ∇g_j as sparse (variable index, value) entries.
struct SparseGradient {
  std::vector<int> index;
  std::vector<double> value;
  void clear() { index.clear(), value.clear(); }
  void add(int i, double v) { index.push_back(i), value.push_back(v); }
};

class ConstrainedProblem {
 public:
  virtual ~ConstrainedProblem() = default;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  // f(x); writes ∇f (num_variables entries) into `gradient`.
  virtual double objective(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const = 0;
  // g(x) (num_constraints entries, feasible when <= 0) and, when `gradients` is given, each ∇g_j.
  virtual void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g,
                           std::vector<SparseGradient>* gradients) const = 0;
};

struct ConstraintReport {
  int outer_iterations = 0;   // multiplier updates performed
  int inner_iterations = 0;   // L-BFGS iterations, summed
  double violation = 0;       // max(0, max_j g_j) at the returned x
  int worst_constraint = -1;  // argmax_j g_j (-1 when there are no constraints)
  bool converged = false;     // violation <= tolerance
  Eigen::VectorXd multipliers;  // λ at exit
};

// Solves in place from the initial `x` (num_variables entries). `lambda` (optional) warm-starts
// the multipliers (num_constraints entries; λ₀ = 0 otherwise). Never throws for non-convergence:
// the report says so and callers decide.
ConstraintReport solve_augmented_lagrangian(const ConstrainedProblem& problem, Eigen::VectorXd& x,
                                            const ConstraintSolverParams& params,
                                            const Eigen::VectorXd* lambda = nullptr);

// Supplement eq. 11-14: the slack-eliminated augmented Lagrangian at given f and g.
double augmented_lagrangian_value(double f, const Eigen::VectorXd& g, const Eigen::VectorXd& lambda,
                                  double mu);
// Supplement eq. 17: λ <- max(λ + μ g, 0).
Eigen::VectorXd update_multipliers(const Eigen::VectorXd& lambda, const Eigen::VectorXd& g, double mu);

}  // namespace loom::physics
