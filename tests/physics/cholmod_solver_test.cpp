// CHOLMOD behind CholmodSolver: solves SPD systems to rounding, reuses its analysis across
// numeric refactorisations of one pattern, names the row where a matrix is not positive
// definite, and agrees with the simplicial LDLT inside the integrator.
#include <gtest/gtest.h>

#include <omp.h>

#include <cstdio>
#include <random>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/physics/cholmod_solver.hpp"
#include "loom/physics/integrator.hpp"
#include "sheet_support.hpp"
#include "spd_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::expect_solver_error;
using loom::test::random_spd;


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

// CHOLMOD reads the lower triangle only, and so does the permuted copy the solver factorises:
// the full symmetric matrix and its lower triangle give the same solution bit for bit, and a new
// pattern (another size) after the first analysis is analysed afresh.
TEST(CholmodSolver, ReadsTheLowerTriangleOnlyAndReanalysesANewPattern) {
  const auto seed = loom::test::test_seed(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  CholmodSolver full, lower;
  for (const int n : {400, 120}) {
    const Eigen::SparseMatrix<double> A = random_spd(n, rng, 0.5);
    Eigen::SparseMatrix<double> L = A.triangularView<Eigen::Lower>();
    L.makeCompressed();
    ASSERT_LT(L.nonZeros(), A.nonZeros());
    full.analyze(A);
    lower.analyze(L);
    EXPECT_EQ(full.factor_nonzeros(), lower.factor_nonzeros());
    ASSERT_EQ(full.factorize(A), -1);
    ASSERT_EQ(lower.factorize(L), -1);
    const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, n);
    const Eigen::VectorXd xf = full.solve(b), xl = lower.solve(b);
    EXPECT_LT((A * xf - b).norm(), 1e-12 * b.norm()) << "n " << n;
    for (int i = 0; i < n; ++i) ASSERT_EQ(xf[i], xl[i]) << "n " << n << " row " << i;
  }
}

// A matrix whose pattern is not the analysed one, or a right-hand side of the wrong size, is a
// SolverError that gives both sizes, never a read out of bounds.
TEST(CholmodSolver, RefusesAPatternOrRightHandSideOtherThanTheAnalysedOnes) {
  const auto seed = loom::test::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Eigen::SparseMatrix<double> A = random_spd(60, rng, 1.0);
  CholmodSolver solver;
  solver.analyze(A);
  ASSERT_EQ(solver.factorize(A), -1);
  Eigen::SparseMatrix<double> B = A;
  B.coeffRef(0, 59) += 0.0;  // a new stored entry
  if (B.nonZeros() == A.nonZeros()) B.coeffRef(1, 58) += 0.0;
  B.makeCompressed();
  ASSERT_NE(B.nonZeros(), A.nonZeros());
  expect_solver_error([&] { solver.factorize(B); }, "the analysed pattern is 60x60");
  // as many entries, one of them elsewhere: (r, c) replaced by (r2, c), below the diagonal
  std::vector<Eigen::Triplet<double>> moved;
  bool done = false;
  for (int c = 0; c < A.outerSize() && !done; ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it)
      if (!done && it.row() > c + 1 && A.coeff(c + 1, c) == 0.0 && it.row() != c + 1) {
        moved.clear();
        for (int cc = 0; cc < A.outerSize(); ++cc)
          for (Eigen::SparseMatrix<double>::InnerIterator jt(A, cc); jt; ++jt)
            if (!(cc == c && jt.row() == it.row())) moved.push_back({static_cast<int>(jt.row()), cc, jt.value()});
        moved.push_back({c + 1, c, 0.0});
        done = true;
      }
  ASSERT_TRUE(done) << "no entry to move";
  Eigen::SparseMatrix<double> D(60, 60);
  D.setFromTriplets(moved.begin(), moved.end());
  D.makeCompressed();
  ASSERT_EQ(D.nonZeros(), A.nonZeros());
  expect_solver_error([&] { solver.factorize(D); }, "not the analysed one");
  const Eigen::SparseMatrix<double> C = random_spd(61, rng, 1.0);
  expect_solver_error([&] { solver.factorize(C); }, "61x61");
  expect_solver_error([&] { solver.solve(Eigen::VectorXd::Ones(59)); },
                                                     "size 59 for a system of size 60");
  // the refused calls left the factorisation usable
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(60);
  EXPECT_LT((A * solver.solve(b) - b).norm(), 1e-12 * b.norm());
}

// A matrix whose rows come in groups of three (a vertex's coordinates) may be ordered on the
// graph of the groups: it solves to rounding with about the fill of the scalar ordering. A size
// that is not a multiple of the group size is refused.
TEST(CholmodSolver, OrdersTheGraphOfGroupsOfRows) {
  const auto seed = loom::test::test_seed(41);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const int groups = 400;
  const Eigen::SparseMatrix<double> G = random_spd(groups, rng, 0.5);
  // G ⊗ (a fixed SPD 3x3 block): every group pair joined in G is a dense 3x3 block
  Eigen::Matrix3d B;
  B << 2.0, 0.3, -0.2, 0.3, 1.5, 0.1, -0.2, 0.1, 1.8;
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < G.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(G, c); it; ++it)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) t.push_back({3 * static_cast<int>(it.row()) + a, 3 * c + b, it.value() * B(a, b)});
  Eigen::SparseMatrix<double> A(3 * groups, 3 * groups);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  CholmodSolver scalar, grouped;
  scalar.analyze(A, 1);
  grouped.analyze(A, 3);
  EXPECT_LT(grouped.factor_nonzeros(), 1.5 * scalar.factor_nonzeros());
  EXPECT_GT(grouped.factor_nonzeros(), 0.5 * scalar.factor_nonzeros());
  ASSERT_EQ(grouped.factorize(A), -1);
  const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, 3 * groups);
  EXPECT_LT((A * grouped.solve(b) - b).norm(), 1e-12 * b.norm());
  Eigen::SparseMatrix<double> bad = A;
  bad.coeffRef(17, 17) = -1e3;  // the row of A named for a non-positive pivot, in A's numbering
  EXPECT_EQ(grouped.factorize(bad), 17);
  expect_solver_error([&] { CholmodSolver().analyze(random_spd(10, rng, 1.0), 3); }, "size 10 cannot be ordered in groups of 3");
  expect_solver_error([&] { CholmodSolver().analyze(A, 0); }, "groups of 0");
}

// With either fill-reducing ordering (the scalar graph's or the vertex graph's) and either
// numeric factorisation (the default tree, or CHOLMOD's own).
TEST(CholmodSolver, AgreesWithTheSimplicialLdltInTheIntegrator) {
  EXPECT_EQ(IntegratorParams{}.cholmod_numeric, CholmodNumeric::Tree);  // the default
  for (const CholmodNumeric numeric : {CholmodNumeric::Tree, CholmodNumeric::Cholmod})
    for (const bool vertex_ordering : {false, true}) {
      State a = loom::test::sheet_state(8, 8, 1.0, 1.0, Material{});
      a.pinned[72] = a.pinned[80] = 1;
      State b = a;
      const MatX3 start = a.x;
      IntegratorParams pa, pb;
      pa.linear_solver = LinearSolver::Cholmod;
      pa.cholmod_numeric = numeric;
      pa.cholmod_vertex_ordering = vertex_ordering;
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
      EXPECT_LT((a.x - b.x).norm(), 1e-10 * a.x.norm())
          << "vertex ordering " << vertex_ordering << " tree " << (numeric == CholmodNumeric::Tree);
    }
}
