// The augmented-Lagrangian solver (METHOD.md §6, supplement §1) against closed-form answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "loom/physics/constraint_solver.hpp"
#include "test_support.hpp"

using namespace loom::physics;

namespace {
// min |x - p|²/2 subject to a_jᵀ x - b_j <= 0 (j = 1..m): projection of p onto a polyhedron.
class Projection : public ConstrainedProblem {
 public:
  Projection(Eigen::VectorXd p, Eigen::MatrixXd A, Eigen::VectorXd b)
      : p_(std::move(p)), A_(std::move(A)), b_(std::move(b)) {}
  int num_variables() const override { return static_cast<int>(p_.size()); }
  int num_constraints() const override { return static_cast<int>(b_.size()); }
  double objective(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    g = x - p_;
    return 0.5 * g.squaredNorm();
  }
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g,
                   std::vector<SparseGradient>* grads) const override {
    g = A_ * x - b_;
    if (!grads) return;
    grads->resize(b_.size());
    for (int j = 0; j < b_.size(); ++j) {
      (*grads)[j].clear();
      for (int i = 0; i < A_.cols(); ++i)
        if (A_(j, i) != 0) (*grads)[j].add(i, A_(j, i));
    }
  }

 private:
  Eigen::VectorXd p_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

ConstraintSolverParams tight() {
  ConstraintSolverParams p;
  p.tolerance = 1e-9;
  p.outer_iterations = 50;
  p.inner_iterations = 200;
  return p;
}
}  // namespace

TEST(AugmentedLagrangian, ProjectsOntoAHalfSpace) {
  const auto seed = loom::test::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::Vector3d a(N(rng), N(rng), N(rng)), p(N(rng), N(rng), N(rng));
    double b = a.dot(p) - 1.0 - std::abs(N(rng));  // p violates aᵀx <= b
    Projection prob(p, a.transpose(), Eigen::VectorXd::Constant(1, b));
    Eigen::VectorXd x = p;
    ConstraintReport r = solve_augmented_lagrangian(prob, x, tight());
    const Eigen::Vector3d expected = p - (a.dot(p) - b) / a.squaredNorm() * a;
    EXPECT_TRUE(r.converged);
    EXPECT_LT((x - expected).norm(), 1e-6) << "trial " << trial;
    EXPECT_LE(r.violation, 1e-9);
    // the multiplier is the KKT one: x - p + λ a = 0
    EXPECT_NEAR(r.multipliers[0], (a.dot(p) - b) / a.squaredNorm(), 1e-5);
  }
}

TEST(AugmentedLagrangian, ProjectsOntoTheIntersectionOfTwoHalfSpaces) {
  // x <= 0 and y <= 0 from p = (1, 2, 3): answer (0, 0, 3); x + y <= -1 and x - y <= 0 from
  // p = (1, 1): the corner (-1/2, -1/2) (both active: p - corner = (3/2)(1,1) = λ1 (1,1) + λ2 (1,-1)).
  {
    Eigen::MatrixXd A(2, 3);
    A << 1, 0, 0, 0, 1, 0;
    Projection prob(Eigen::Vector3d(1, 2, 3), A, Eigen::Vector2d::Zero());
    Eigen::VectorXd x = Eigen::Vector3d(1, 2, 3);
    ConstraintReport r = solve_augmented_lagrangian(prob, x, tight());
    EXPECT_TRUE(r.converged);
    EXPECT_LT((x - Eigen::Vector3d(0, 0, 3)).norm(), 1e-6);
  }
  {
    Eigen::MatrixXd A(2, 2);
    A << 1, 1, 1, -1;
    Projection prob(Eigen::Vector2d(1, 1), A, Eigen::Vector2d(-1, 0));
    Eigen::VectorXd x = Eigen::Vector2d(1, 1);
    ConstraintReport r = solve_augmented_lagrangian(prob, x, tight());
    EXPECT_TRUE(r.converged);
    EXPECT_LT((x - Eigen::Vector2d(-0.5, -0.5)).norm(), 1e-6);
    EXPECT_NEAR(r.multipliers[0], 1.5, 1e-5);
    EXPECT_NEAR(r.multipliers[1], 0.0, 1e-5);
  }
}

TEST(AugmentedLagrangian, ProjectsOntoABox) {
  const auto seed = loom::test::test_seed(6);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-3, 3);
  const int d = 5;
  Eigen::MatrixXd A(2 * d, d);
  A.setZero();
  Eigen::VectorXd lo(d), hi(d), b(2 * d);
  for (int i = 0; i < d; ++i) {
    lo[i] = -1.0 - 0.1 * i, hi[i] = 0.5 + 0.2 * i;
    A(2 * i, i) = 1, b[2 * i] = hi[i];        // x_i <= hi
    A(2 * i + 1, i) = -1, b[2 * i + 1] = -lo[i];  // -x_i <= -lo
  }
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd p(d);
    for (int i = 0; i < d; ++i) p[i] = U(rng);
    Projection prob(p, A, b);
    Eigen::VectorXd x = p;
    ConstraintReport r = solve_augmented_lagrangian(prob, x, tight());
    EXPECT_TRUE(r.converged);
    EXPECT_LT((x - p.cwiseMax(lo).cwiseMin(hi)).norm(), 1e-6) << "trial " << trial;
  }
}

TEST(AugmentedLagrangian, InactiveConstraintsLeaveThePointUnchanged) {
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 0, 1, 1, 1;
  Projection prob(Eigen::Vector2d(-0.3, -0.4), A, Eigen::Vector3d(1, 1, 1));
  Eigen::VectorXd x = Eigen::Vector2d(-0.3, -0.4);
  ConstraintReport r = solve_augmented_lagrangian(prob, x, tight());
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(x, Eigen::VectorXd(Eigen::Vector2d(-0.3, -0.4)));
  EXPECT_EQ(r.multipliers.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.outer_iterations, 1);
  // also from a different, feasible start: moves to p, which is feasible
  Eigen::VectorXd y = Eigen::Vector2d(0.5, -1.0);
  r = solve_augmented_lagrangian(prob, y, tight());
  EXPECT_LT((y - Eigen::Vector2d(-0.3, -0.4)).norm(), 1e-8);
}

TEST(AugmentedLagrangian, MultiplierUpdateIsMaxOfLambdaPlusMuG) {
  Eigen::VectorXd lambda(4), g(4);
  lambda << 0.0, 2.0, 1.0, 0.5;
  g << 0.3, -0.5, -0.002, 0.0;
  const double mu = 1e3;
  Eigen::VectorXd expected(4);
  expected << 300.0, 0.0, 0.0, 0.5;  // max(0 + 300, 0), max(2 - 500, 0), max(1 - 2, 0), 0.5
  EXPECT_LT((update_multipliers(lambda, g, mu) - expected).norm(), 1e-12);
}

TEST(AugmentedLagrangian, ValueEqualsTheSlackMinimum) {
  // supplement eq. 3-11: min_{s>=0} λ(g+s) + μ/2 (g+s)² = μ/2 max(g + λ/μ, 0)² - λ²/(2μ)
  const double mu = 7.0;
  for (double lambda : {0.0, 0.5, 3.0})
    for (double g : {-2.0, -0.3, 0.0, 0.4, 1.5}) {
      double best = INFINITY;
      for (int k = 0; k <= 400000; ++k) {
        const double s = k * 1e-5;
        best = std::min(best, lambda * (g + s) + 0.5 * mu * (g + s) * (g + s));
      }
      const double v = augmented_lagrangian_value(0.0, Eigen::VectorXd::Constant(1, g),
                                                  Eigen::VectorXd::Constant(1, lambda), mu);
      EXPECT_NEAR(v, best, 1e-8) << "λ " << lambda << " g " << g;
    }
}

TEST(AugmentedLagrangian, ReportsNonConvergenceWithinTheBudget) {
  Projection prob(Eigen::Vector2d(5, 5), Eigen::RowVector2d(1, 0), Eigen::VectorXd::Constant(1, 0.0));
  ConstraintSolverParams p;
  p.mu = 1e-3;  // far too weak a penalty for one multiplier update
  p.outer_iterations = 1;
  p.tolerance = 1e-9;
  Eigen::VectorXd x = Eigen::Vector2d(5, 5);
  ConstraintReport r = solve_augmented_lagrangian(prob, x, p);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.outer_iterations, 1);
  EXPECT_GT(r.violation, 1.0);
  EXPECT_EQ(r.worst_constraint, 0);
}
