// Smoothed-aggregation multigrid preconditioner (physics/multigrid.hpp): the V-cycle is a
// symmetric positive definite operator, the tentative prolongator reproduces the near-nullspace,
// the Galerkin operators are SPD, PCG solves the implicit step's system to the Cholesky answer
// with iteration counts bounded under refinement (unlike the diagonal preconditioner), and bad
// parameters give a ConfigError naming the key.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <cstdio>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/multigrid.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;

namespace {
// The benchmark's scene: a 1 m sheet of (cells+1)² vertices hanging from its top corners,
// stepped 3 times with Cholesky; the matrix of the last step (pins eliminated).
struct SheetSystem {
  State state;
  StepInputs inputs;
  Integrator integ;
  explicit SheetSystem(int cells) {
    Material mat;
    mat.damping = 0.001;
    state = loom::test::sheet_state(cells, cells, 1.0, 1.0, mat);
    const int n = state.num_vertices();
    state.pinned[n - 1] = state.pinned[n - 1 - cells] = 1;
    inputs.dt = 0.005;
    inputs.forces.gravity = Eigen::Vector3d(0, -9.8, -0.5);
    for (int k = 0; k < 3; ++k) {
      inputs.step_index = k;
      integ.step(state, inputs);
    }
  }
  const SparseMatrixD& A() const { return integ.system().matrix(); }
};

MultigridParams small_coarse() {
  MultigridParams p;
  p.coarse_size = 60;  // forces several levels on small sheets
  return p;
}

Eigen::VectorXd random_vector(Eigen::Index n, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = N(rng);
  return v;
}

int pcg_iterations(const SparseMatrixD& A, const Eigen::VectorXd& b, const MatX3& x, double tol) {
  Multigrid mg(MultigridParams{});
  mg.setup(A, x);
  Eigen::VectorXd sol = Eigen::VectorXd::Zero(b.size());
  const PcgResult r = pcg_solve(A, b, sol, mg, tol, 1000);
  EXPECT_TRUE(r.converged);
  return r.iterations;
}
int jacobi_iterations(const SparseMatrixD& A, const Eigen::VectorXd& b, double tol) {
  Eigen::ConjugateGradient<SparseMatrixD, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
  cg.setTolerance(tol);
  cg.setMaxIterations(100000);
  cg.compute(A);
  Eigen::VectorXd sol = cg.solve(b);
  EXPECT_EQ(cg.info(), Eigen::Success);
  return static_cast<int>(cg.iterations());
}
}  // namespace

TEST(Multigrid, VcycleIsSymmetricAndPositive) {
  const auto seed = loom::test::test_seed(3101);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  SheetSystem sys(24);
  for (bool rotations : {false, true}) {
    MultigridParams p = small_coarse();
    p.rotations = rotations;
    p.smoother_sweeps = rotations ? 2 : 1;
    Multigrid mg(p);
    mg.setup(sys.A(), sys.state.x);
    ASSERT_GE(mg.num_levels(), 3) << "rotations " << rotations;
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd u = random_vector(sys.A().rows(), rng), v = random_vector(sys.A().rows(), rng);
      Eigen::VectorXd Mu, Mv;
      mg.apply(u, Mu);
      mg.apply(v, Mv);
      const double a = u.dot(Mv), b = Mu.dot(v);
      EXPECT_NEAR(a, b, 1e-10 * u.norm() * Mv.norm()) << "rotations " << rotations << " trial " << trial;
      EXPECT_GT(v.dot(Mv), 0.0);
      EXPECT_GT(u.dot(Mu), 0.0);
      ASSERT_GT((Mv - v).norm(), 1e-3 * v.norm()) << "the V-cycle is not the identity";
    }
  }
}

TEST(Multigrid, TentativeProlongatorReproducesTheNearNullspace) {
  SheetSystem sys(20);
  for (bool rotations : {false, true}) {
    MultigridParams p = small_coarse();
    p.rotations = rotations;
    Multigrid mg(p);
    mg.setup(sys.A(), sys.state.x);
    ASSERT_GE(mg.num_levels(), 3);
    for (int l = 0; l + 1 < mg.num_levels(); ++l) {
      const MultigridLevel& fine = mg.level(l);
      const MultigridLevel& coarse = mg.level(l + 1);
      ASSERT_EQ(fine.nullspace.cols(), rotations ? 6 : 3);
      ASSERT_LT(coarse.nullspace.rows(), fine.nullspace.rows()) << "level " << l << " does not coarsen";
      const Eigen::MatrixXd reproduced = fine.P_tent * coarse.nullspace;
      EXPECT_LT((reproduced - fine.nullspace).norm(), 1e-7 * fine.nullspace.norm()) << "level " << l;
      if (l == 0) {  // P·1_coarse = 1 per component
        for (int c = 0; c < 3; ++c)
          for (Eigen::Index i = 0; i < reproduced.rows(); ++i)
            ASSERT_NEAR(reproduced(i, c), i % 3 == c ? 1.0 : 0.0, 1e-10) << "row " << i << " component " << c;
      }
      // the columns of P_tent are orthonormal (or dead)
      const Eigen::MatrixXd G = Eigen::MatrixXd(fine.P_tent.transpose() * fine.P_tent);
      Eigen::VectorXd expect = Eigen::VectorXd::Ones(G.rows());
      for (int d : fine.dead) expect[d] = 0.0;
      EXPECT_LT((G - Eigen::MatrixXd(expect.asDiagonal())).norm(), 1e-9) << "level " << l;
    }
  }
}

TEST(Multigrid, AggregationCoversEveryNodeDeterministically) {
  SheetSystem sys(20);
  int na = 0, nb = 0;
  const std::vector<int> a = aggregate_nodes(sys.A(), 3, 0.0, na);
  const std::vector<int> b = aggregate_nodes(sys.A(), 3, 0.0, nb);
  ASSERT_EQ(a, b);
  ASSERT_EQ(static_cast<int>(a.size()), sys.state.num_vertices());
  std::vector<int> size(na, 0);
  for (int g : a) {
    ASSERT_GE(g, 0);
    ASSERT_LT(g, na);
    ++size[g];
  }
  for (int s : size) EXPECT_GT(s, 0);
  // a triangle mesh coarsens by several vertices per aggregate; the two pins stay alone
  EXPECT_LT(na, sys.state.num_vertices() / 4);
  const int n = sys.state.num_vertices();
  EXPECT_EQ(size[a[n - 1]], 1);
  EXPECT_EQ(size[a[n - 1 - 20]], 1);
}

TEST(Multigrid, GalerkinOperatorsAreSpd) {
  SheetSystem sys(24);
  Multigrid mg(small_coarse());
  mg.setup(sys.A(), sys.state.x);
  ASSERT_GE(mg.num_levels(), 3);
  for (int l = 1; l < mg.num_levels(); ++l) {
    const SparseMatrixD& Ac = mg.level_matrix(l);
    const SparseMatrixD At = Ac.transpose();
    EXPECT_LT((Ac - At).norm(), 1e-12 * Ac.norm()) << "level " << l;
    if (Ac.rows() <= 2000) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(Ac)};
      EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "level " << l;
    } else {
      Eigen::SimplicialLLT<SparseMatrixD> llt(Ac);
      EXPECT_EQ(llt.info(), Eigen::Success) << "level " << l;
    }
  }
  EXPECT_GT(mg.operator_complexity(), 1.0);
  EXPECT_LT(mg.operator_complexity(), 3.0);
}

// The numeric Galerkin kernel on fixed patterns equals Eigen's product R A P (+ identity on the
// dead dofs), after setup and after an update with new values of the same pattern.
TEST(Multigrid, GalerkinProductMatchesEigenAfterUpdate) {
  SheetSystem sys(20);
  SparseMatrixD A = sys.A();
  Multigrid mg(small_coarse());
  mg.setup(A, sys.state.x);
  ASSERT_GE(mg.num_levels(), 3);
  auto check = [&](const char* when) {
    for (int l = 0; l + 1 < mg.num_levels(); ++l) {
      const MultigridLevel& L = mg.level(l);
      SparseMatrixD expect = SparseMatrixD(L.P.transpose()) * (mg.level_matrix(l) * L.P);
      for (int d : L.dead) expect.coeffRef(d, d) += 1.0;
      const SparseMatrixD diff = mg.level_matrix(l + 1) - expect;
      EXPECT_LT(diff.norm(), 1e-12 * expect.norm()) << when << " level " << l;
    }
  };
  check("setup");
  const SparseMatrixD before = mg.level_matrix(1);
  for (Eigen::Index k = 0; k < A.nonZeros(); ++k) A.valuePtr()[k] *= 2.0;
  for (Eigen::Index i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += 1e-3;
  mg.update(A);
  ASSERT_GT((mg.level_matrix(1) - before).norm(), 0.1 * before.norm()) << "update did not change the values";
  check("update");
}

TEST(Multigrid, PcgMatchesCholesky) {
  const auto seed = loom::test::test_seed(3102);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  SheetSystem sys(40);
  const SparseMatrixD& A = sys.A();
  const Eigen::VectorXd b = random_vector(A.rows(), rng);
  Multigrid mg(small_coarse());
  mg.setup(A, sys.state.x);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
  const PcgResult r = pcg_solve(A, b, x, mg, 1e-10, 500);
  ASSERT_TRUE(r.converged) << r.iterations << " iterations, residual " << r.relative_residual;
  EXPECT_LE((b - A * x).norm(), 1e-10 * b.norm() * (1 + 1e-9));
  EXPECT_NEAR(r.relative_residual, (b - A * x).norm() / b.norm(), 1e-12);
  Eigen::SimplicialLDLT<SparseMatrixD> ldlt(A);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd xc = ldlt.solve(b);
  EXPECT_LT((x - xc).norm(), 1e-6 * xc.norm());
  // warm start from the answer: no iteration needed
  const PcgResult again = pcg_solve(A, b, x, mg, 1e-8, 500);
  EXPECT_EQ(again.iterations, 0);
}

TEST(Multigrid, IterationsStayBoundedUnderRefinement) {
  const auto seed = loom::test::test_seed(3103);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const double tol = 1e-8;
  std::vector<int> mg_its, jacobi_its;
  for (int cells : {16, 32, 64}) {  // 4x vertices per refinement
    SheetSystem sys(cells);
    const Eigen::VectorXd b = random_vector(sys.A().rows(), rng);
    mg_its.push_back(pcg_iterations(sys.A(), b, sys.state.x, tol));
    jacobi_its.push_back(jacobi_iterations(sys.A(), b, tol));
    std::printf("%d cells: multigrid %d, diagonal %d iterations\n", cells, mg_its.back(), jacobi_its.back());
  }
  for (std::size_t k = 1; k < mg_its.size(); ++k) {
    EXPECT_LT(mg_its[k], 1.5 * mg_its[k - 1]) << "multigrid iterations grow at refinement " << k;
    // the same assertion fails for the diagonal preconditioner (the test can tell them apart)
    EXPECT_GE(jacobi_its[k], 1.5 * jacobi_its[k - 1]) << "diagonal iterations at refinement " << k;
  }
}

TEST(Multigrid, IntegratorStepMatchesCholesky) {
  SheetSystem a(12), b(12);
  IntegratorParams ip;
  ip.linear_solver = LinearSolver::ConjugateGradient;
  ip.cg_preconditioner = CgPreconditioner::Multigrid;
  ip.cg_tolerance = 1e-12;
  ip.multigrid.coarse_size = 30;
  Integrator mg(ip);
  double moved = 0;
  for (int k = 0; k < 5; ++k) {
    a.inputs.step_index = b.inputs.step_index = 3 + k;
    const MatX3 before = a.state.x;
    const StepReport r = mg.step(a.state, a.inputs);
    b.integ.step(b.state, b.inputs);
    EXPECT_GT(r.linear_iterations, 0);
    EXPECT_LE(r.linear_residual, 1e-12);
    moved += (a.state.x - before).norm();
  }
  ASSERT_GT(moved, 1e-4);
  EXPECT_LT((a.state.x - b.state.x).norm(), 1e-8);
}

TEST(Multigrid, NonConvergenceIsAClearError) {
  SheetSystem sys(12);
  IntegratorParams ip;
  ip.linear_solver = LinearSolver::ConjugateGradient;
  ip.cg_preconditioner = CgPreconditioner::Multigrid;
  ip.cg_tolerance = 1e-15;
  ip.cg_max_iterations = 1;
  ip.cg_warm_start = false;
  ip.multigrid.coarse_size = 30;
  Integrator integ(ip);
  sys.inputs.step_index = 7;
  try {
    integ.step(sys.state, sys.inputs);
    FAIL() << "expected SolverError";
  } catch (const loom::SolverError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("step 7"), std::string::npos) << what;
    EXPECT_NE(what.find("CG did not converge"), std::string::npos) << what;
  }
}

TEST(Multigrid, BadParametersNameTheKey) {
  IntegratorParams ip;
  try {
    loom::core::read_params(loom::core::json::parse(R"({"multigrid": {"coarse_size": 0}})"), ip);
    FAIL() << "expected ConfigError";
  } catch (const loom::ConfigError& e) {
    EXPECT_NE(e.key_path().find("multigrid.coarse_size"), std::string::npos) << e.what();
  }
  loom::core::read_params(loom::core::json::parse(R"({"cg_preconditioner": "multigrid", "multigrid": {"coarse_size": 80}})"), ip);
  EXPECT_EQ(ip.cg_preconditioner, CgPreconditioner::Multigrid);
  EXPECT_EQ(ip.multigrid.coarse_size, 80);

  MultigridParams p;
  p.coarse_size = 0;
  try {
    Multigrid mg(p);
    FAIL() << "expected ConfigError";
  } catch (const loom::ConfigError& e) {
    EXPECT_EQ(e.key_path(), "multigrid.coarse_size") << e.what();
  }
  p = {};
  p.prolongator_damping = 0;
  EXPECT_THROW(Multigrid{p}, loom::ConfigError);
}

// A system at or below coarse_size is a single level: the preconditioner is the exact solve.
TEST(Multigrid, SmallSystemIsOneExactLevel) {
  const auto seed = loom::test::test_seed(3104);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  SheetSystem sys(6);
  MultigridParams p;
  p.coarse_size = static_cast<int>(sys.A().rows());
  Multigrid mg(p);
  mg.setup(sys.A(), sys.state.x);
  ASSERT_EQ(mg.num_levels(), 1);
  const Eigen::VectorXd b = random_vector(sys.A().rows(), rng);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(b.size());
  const PcgResult r = pcg_solve(sys.A(), b, x, mg, 1e-10, 10);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
}

// A new sparsity pattern (another mesh) rebuilds the hierarchy: the steps still match Cholesky.
TEST(Multigrid, IntegratorRebuildsTheHierarchyWhenThePatternChanges) {
  IntegratorParams ip;
  ip.linear_solver = LinearSolver::ConjugateGradient;
  ip.cg_preconditioner = CgPreconditioner::Multigrid;
  ip.cg_tolerance = 1e-12;
  ip.multigrid.coarse_size = 30;
  Integrator mg(ip);
  for (int cells : {12, 9, 12}) {
    SheetSystem a(cells), b(cells);
    a.inputs.step_index = b.inputs.step_index = 3;
    const StepReport r = mg.step(a.state, a.inputs);
    b.integ.step(b.state, b.inputs);
    EXPECT_TRUE(r.pattern_rebuilt) << cells;
    EXPECT_LT((a.state.x - b.state.x).norm(), 1e-8) << cells;
  }
}
