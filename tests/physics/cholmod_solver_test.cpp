// CHOLMOD behind CholmodSolver: solves SPD systems to rounding, reuses its analysis across
// numeric refactorisations of one pattern, names the row where a matrix is not positive
// definite, and agrees with the simplicial LDLT inside the integrator.
#include <gtest/gtest.h>

#include <omp.h>

#include <cstdio>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/physics/cholmod_solver.hpp"
#include "loom/physics/integrator.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;

namespace {
// A random sparse SPD matrix: a 1-D Laplacian-like band plus random couplings, diagonally dominant.
Eigen::SparseMatrix<double> random_spd(int n, std::mt19937_64& rng, double shift) {
  std::uniform_real_distribution<double> U(-1, 1);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd row_sum = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < 4 * n; ++k) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const double v = U(rng);
    t.push_back({i, j, v}), t.push_back({j, i, v});
    row_sum[i] += std::abs(v), row_sum[j] += std::abs(v);
  }
  for (int i = 0; i < n; ++i) t.push_back({i, i, row_sum[i] + shift});
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}
}  // namespace

TEST(CholmodSolver, SolvesSpdSystemsAndRefactorsWithTheSameAnalysis) {
  const auto seed = loom::test::test_seed(2024);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  Eigen::SparseMatrix<double> A = random_spd(300, rng, 1.0);
  CholmodSolver solver;
  EXPECT_FALSE(solver.analyzed());
  solver.analyze(A);
  ASSERT_TRUE(solver.analyzed());
  EXPECT_GT(solver.factor_nonzeros(), 0.0);
  for (int round = 0; round < 3; ++round) {
    // same pattern, new values: only the numeric factorisation is redone
    for (Eigen::Index k = 0; k < A.nonZeros(); ++k) A.valuePtr()[k] *= 1.0 + 0.1 * round;
    ASSERT_EQ(solver.factorize(A), -1);
    const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, 300);
    const Eigen::VectorXd x = solver.solve(b);
    EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm()) << "round " << round;
  }
}

// IntegratorParams::cholmod_openmp: CHOLMOD with and without its OpenMP regions computes the
// same factors bit for bit (the regions only split copies and scatters), and the serial mode
// restores the caller's OpenMP max-active-levels after each call. The random couplings leave
// large supernodes, which is where CHOLMOD opens its parallel regions.
TEST(CholmodSolver, SerialAndOpenMpModesGiveTheSameSolutionBitForBit) {
  const auto seed = loom::test::test_seed(99);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const int n = 1500;
  const Eigen::SparseMatrix<double> A = random_spd(n, rng, 0.5);
  const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, n);
  const int levels = omp_get_max_active_levels();
  CholmodSolver serial(false), parallel(true);
  EXPECT_FALSE(serial.openmp());
  EXPECT_TRUE(parallel.openmp());
  serial.analyze(A);
  parallel.analyze(A);
  EXPECT_GT(serial.factor_nonzeros(), 50.0 * n);  // fill large enough for big supernodes
  ASSERT_EQ(serial.factorize(A), -1);
  ASSERT_EQ(parallel.factorize(A), -1);
  const Eigen::VectorXd xs = serial.solve(b), xp = parallel.solve(b);
  EXPECT_EQ(omp_get_max_active_levels(), levels);
  EXPECT_LT((A * xs - b).norm(), 1e-10 * b.norm());
  for (int i = 0; i < n; ++i) ASSERT_EQ(xs[i], xp[i]) << "row " << i;
}

TEST(CholmodSolver, NamesTheRowWhereTheMatrixIsNotPositiveDefinite) {
  const auto seed = loom::test::test_seed(7);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  Eigen::SparseMatrix<double> A = random_spd(50, rng, 1.0);
  A.coeffRef(17, 17) = -1e3;  // one very negative pivot
  CholmodSolver solver;
  solver.analyze(A);
  EXPECT_EQ(solver.factorize(A), 17);
  EXPECT_THROW(CholmodSolver().factorize(A), loom::SolverError);  // not analysed
}

TEST(CholmodSolver, AgreesWithTheSimplicialLdltInTheIntegrator) {
  State a = loom::test::sheet_state(8, 8, 1.0, 1.0, Material{});
  a.pinned[72] = a.pinned[80] = 1;
  State b = a;
  const MatX3 start = a.x;
  IntegratorParams pa, pb;
  pa.linear_solver = LinearSolver::Cholmod;
  pb.linear_solver = LinearSolver::Cholesky;
  Integrator ia(pa), ib(pb);
  StepInputs in;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, 0);
  for (int k = 0; k < 20; ++k) {
    in.step_index = k;
    EXPECT_LT(ia.step(a, in).linear_residual, 1e-12);
    ib.step(b, in);
  }
  EXPECT_GT((a.x - start).norm(), 1e-3) << "nothing moved";
  EXPECT_LT((a.x - b.x).norm(), 1e-10 * a.x.norm());
}
