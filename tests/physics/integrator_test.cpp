// Backward Euler (METHOD.md §4): momentum conservation, free fall, pins, solver options and the
// clear errors for a singular system, a NaN in the state and a non-converging strain limit.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <limits>

#include "loom/core/errors.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/nested_dissection.hpp"
#include "loom/physics/strain_limiting.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;

namespace {
Material soft_material() {
  Material m;
  m.k0 = 200, m.k1 = 40, m.k2 = 150, m.k3 = 60, m.bending = 1e-4, m.damping = 0.002;
  return m;
}

void expect_error_contains(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL() << "expected SolverError";
  } catch (const loom::SolverError& e) {
    for (const auto& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Integrator, MomentumIsConservedWithoutExternalForce) {
  const auto seed = loom::test::test_seed(404);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (auto solver : {LinearSolver::Cholmod, LinearSolver::Cholesky, LinearSolver::ConjugateGradient}) {
    State s = loom::test::sheet_state(5, 4, 1.0, 0.8, soft_material());
    loom::test::jiggle(s, rng, 0.05);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    for (int i = 0; i < s.num_vertices(); ++i) s.v.row(i) << U(rng), U(rng), U(rng);
    const Eigen::Vector3d p0 = momentum(s);
    ASSERT_GT(p0.norm(), 1e-3);
    IntegratorParams ip;
    ip.linear_solver = solver;
    ip.cg_tolerance = 1e-12;
    Integrator integ(ip);
    StepInputs in;
    in.dt = 0.005;
    double moved = 0;
    for (int k = 0; k < 20; ++k) {
      in.step_index = k;
      const MatX3 before = s.x;
      StepReport r = integ.step(s, in);
      moved += (s.x - before).norm();
      EXPECT_GT(r.elastic_energy, 0.0);
    }
    ASSERT_GT(moved, 1e-3) << "nothing moved";
    EXPECT_LT((momentum(s) - p0).norm(), 1e-9 * p0.norm());
  }
}

TEST(Integrator, FreeFallFollowsHalfGTSquaredToIntegratorAccuracy) {
  State s = loom::test::sheet_state(3, 3, 1.0, 1.0, soft_material());
  const MatX3 x_start = s.x;
  Integrator integ;
  StepInputs in;
  in.dt = 0.005;
  const double g = 9.8;
  in.forces.gravity = Eigen::Vector3d(0, 0, -g);
  const int steps = 100;
  for (int k = 0; k < steps; ++k) {
    in.step_index = k;
    integ.step(s, in);
  }
  const double t = steps * in.dt;
  // backward Euler: v_k = -g k dt, x_n = -g dt² n(n+1)/2 = -(g t²/2)(1 + 1/n)
  const double drop_be = g * in.dt * in.dt * steps * (steps + 1) / 2.0;
  for (int i = 0; i < s.num_vertices(); ++i) {
    const double drop = x_start(i, 2) - s.x(i, 2);
    EXPECT_NEAR(drop, drop_be, 1e-9);
    EXPECT_NEAR(drop, 0.5 * g * t * t, 0.5 * g * in.dt * t + 1e-9);  // first-order error
    EXPECT_NEAR(s.v(i, 2), -g * t, 1e-9);
    EXPECT_NEAR(s.x(i, 0), x_start(i, 0), 1e-12);
  }
}

TEST(Integrator, PinnedVerticesLandOnTheirTargets) {
  State s = loom::test::sheet_state(4, 4, 1.0, 1.0, soft_material());
  const int a = 20, b = 24;  // the two top corners of the 5 x 5 grid
  s.pinned[a] = s.pinned[b] = 1;
  const MatX3 x_start = s.x;
  Integrator integ;
  StepInputs in;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, 0);
  in.pin_vertices = {a};
  for (int k = 0; k < 10; ++k) {
    in.step_index = k;
    in.pin_targets = MatX3(1, 3);
    in.pin_targets.row(0) = x_start.row(a) + Eigen::RowVector3d(0.01 * (k + 1), 0, 0);
    integ.step(s, in);
    EXPECT_EQ(s.x.row(a), in.pin_targets.row(0));
    EXPECT_NEAR(s.v(a, 0), 0.01 / in.dt, 1e-9);
    EXPECT_EQ(s.x.row(b), x_start.row(b));  // pinned without a target: stays put
  }
  EXPECT_LT(s.x(12, 1), x_start(12, 1) - 1e-3) << "the free cloth should sag";
}

TEST(Integrator, DirectAndConjugateGradientSolvesAgree) {
  State a = loom::test::sheet_state(6, 6, 1.0, 1.0, soft_material());
  a.pinned[42] = a.pinned[48] = 1;
  State b = a;
  IntegratorParams cg;
  cg.linear_solver = LinearSolver::ConjugateGradient;
  cg.cg_tolerance = 1e-12;
  Integrator ia, ib(cg);
  StepInputs in;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, 0);
  int iterations = 0;
  for (int k = 0; k < 20; ++k) {
    in.step_index = k;
    ia.step(a, in);
    iterations += ib.step(b, in).linear_iterations;
  }
  EXPECT_GT(iterations, 0);
  EXPECT_LT((a.x - b.x).norm(), 1e-8 * a.x.norm());
  EXPECT_EQ(ia.system().pattern_builds(), 1) << "the sparsity pattern must be reused across steps";
}

TEST(Integrator, SingularSystemNamesStepAndVertex) {
  Material m;
  m.k0 = m.k1 = m.k2 = m.k3 = 0, m.bending = 0;  // no stiffness at all
  State s = loom::test::sheet_state(2, 2, 1.0, 1.0, m);
  s.mass[4] = 0.0;  // a massless, stiffness-free vertex: a zero row
  StepInputs in;
  in.step_index = 12;
  const MatX3 before = s.x;
  for (LinearSolver direct : {LinearSolver::Cholmod, LinearSolver::Cholesky}) {
    IntegratorParams ip;
    ip.linear_solver = direct;
    Integrator integ(ip);
    expect_error_contains([&] { integ.step(s, in); }, {"step 12", "singular", "vertex 4"});
    EXPECT_EQ(s.x, before) << "a failed step must leave the state as it was";
  }
  IntegratorParams cg;
  cg.linear_solver = LinearSolver::ConjugateGradient;
  Integrator icg(cg);
  expect_error_contains([&] { icg.step(s, in); }, {"step 12", "singular", "vertex 4"});
}

TEST(Integrator, NaNInTheStateNamesStepAndVertex) {
  State s = loom::test::sheet_state(3, 3, 1.0, 1.0, soft_material());
  s.x(7, 1) = std::nan("");
  Integrator integ;
  StepInputs in;
  in.step_index = 3;
  expect_error_contains([&] { integ.step(s, in); }, {"step 3", "NaN", "vertex 7"});
}

TEST(Integrator, NonFiniteElementNamesTheFace) {
  State s = loom::test::sheet_state(2, 2, 1.0, 1.0, soft_material());
  s.Dm_inv(5, 2) = std::numeric_limits<double>::infinity();  // corrupted rest data of face 5
  Integrator integ;
  StepInputs in;
  in.step_index = 9;
  expect_error_contains([&] { integ.step(s, in); }, {"step 9", "not finite", "face 5"});
}

TEST(Integrator, NonConvergingStrainLimitIsAClearError) {
  Material m = soft_material();
  m.strain_limits.enabled = true;
  State s = loom::test::sheet_state(3, 3, 1.0, 1.0, m);
  for (int i = 0; i < s.num_vertices(); ++i) s.x(i, 0) *= 1.5;
  ConstraintSolverParams sp;
  sp.outer_iterations = 1;
  sp.inner_iterations = 1;
  sp.tolerance = 1e-12;
  Integrator integ(IntegratorParams{}, sp);
  StepInputs in;
  in.step_index = 5;
  const MatX3 before = s.x;
  expect_error_contains([&] { integ.step(s, in); }, {"step 5", "strain limiting did not converge", "face"});
  EXPECT_EQ(s.x, before);
}

TEST(Integrator, StrainLimitedStepEndsWithinTheLimits) {
  Material m = soft_material();
  m.strain_limits.enabled = true;
  State s = loom::test::sheet_state(3, 3, 1.0, 1.0, m);
  for (int i = 0; i < s.num_vertices(); ++i) s.x(i, 0) *= 1.2;
  ASSERT_GT(principal_stretch_range(s)[1], 1.1);
  Integrator integ;
  StepInputs in;
  StepReport r = integ.step(s, in);
  EXPECT_TRUE(r.strain_limits.converged);
  EXPECT_GT(r.strain_limits.inner_iterations, 0);
  const Eigen::Vector2d range = principal_stretch_range(s);
  EXPECT_LE(range[1], m.strain_limits.max + 1e-4);
  EXPECT_GE(range[0], m.strain_limits.min - 1e-4);
}

TEST(Integrator, NestedDissectionAndAmdOrderingsGiveTheSameStep) {
  State a = loom::test::sheet_state(9, 7, 1.0, 0.8, soft_material());
  a.pinned[0] = 1;
  const auto seed = loom::test::test_seed(8);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  loom::test::jiggle(a, rng, 0.03);
  State b = a;
  IntegratorParams amd;
  amd.ordering = FillOrdering::Amd;
  IntegratorParams nd;
  nd.ordering = FillOrdering::NestedDissection;
  nd.dissection_leaf_size = 8;
  Integrator ia(amd), ib(nd);
  StepInputs in;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, 0);
  for (int k = 0; k < 5; ++k) {
    ia.step(a, in);
    ib.step(b, in);
  }
  EXPECT_GT((a.x - loom::test::sheet_state(9, 7, 1.0, 0.8).x).norm(), 1e-3);
  EXPECT_LT((a.x - b.x).norm(), 1e-10 * a.x.norm());
  EXPECT_LT((a.v - b.v).norm(), 1e-8 * std::max(1.0, a.v.norm()));
}

TEST(Integrator, NestedDissectionOrderIsAPermutation) {
  for (int leaf : {1, 5, 64}) {
    State s = loom::test::sheet_state(11, 6);
    std::vector<int> order = nested_dissection_order(s, leaf);
    ASSERT_EQ(static_cast<int>(order.size()), s.num_vertices());
    std::sort(order.begin(), order.end());
    for (int i = 0; i < s.num_vertices(); ++i) EXPECT_EQ(order[i], i);
  }
}
