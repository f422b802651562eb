// SupernodalCholesky, Loom's tree-parallel numeric factorisation on CHOLMOD's analysis
// (CholmodSolver with tree on): it solves SPD systems as CHOLMOD does (to rounding), gives the
// same solution bit for bit for 1, 2 and 3 threads and any task grouping, names the same row as
// CHOLMOD for a non-positive pivot, refuses to solve without a factor, and refuses a symbolic
// pattern that is not a supernodal factor of the matrix, naming the supernode or entry (the
// integrator with it: CholmodSolver.AgreesWithTheSimplicialLdltInTheIntegrator).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <tbb/global_control.h>

#include "loom/core/errors.hpp"
#include "loom/physics/cholmod_solver.hpp"
#include "loom/physics/supernodal_cholesky.hpp"
#include "spd_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::expect_solver_error;
using loom::test::random_spd;

namespace {
// A cloth-like matrix: a grid's 9-point stencil of 3x3 blocks (vertex i couples to its 8
// neighbours), SPD by diagonal dominance.
Eigen::SparseMatrix<double> grid_matrix(int side, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<Eigen::Triplet<double>> t;
  const int n = side * side;
  Eigen::VectorXd row_sum = Eigen::VectorXd::Zero(3 * n);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      for (int dy = 0; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dy == 0 && dx <= 0) continue;
          const int X = x + dx, Y = y + dy;
          if (X < 0 || X >= side || Y >= side) continue;
          const int i = y * side + x, j = Y * side + X;
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
              const double v = 0.3 * U(rng);
              t.push_back({3 * i + a, 3 * j + b, v}), t.push_back({3 * j + b, 3 * i + a, v});
              row_sum[3 * i + a] += std::abs(v), row_sum[3 * j + b] += std::abs(v);
            }
        }
  for (int i = 0; i < 3 * n; ++i) t.push_back({i, i, row_sum[i] + 0.1});
  Eigen::SparseMatrix<double> A(3 * n, 3 * n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

}  // namespace

TEST(SupernodalCholesky, SolvesAsCholmodDoesAndRefactorsWithTheSameAnalysis) {
  const auto seed = loom::test::test_seed(61);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (int shape = 0; shape < 3; ++shape) {
    Eigen::SparseMatrix<double> A = shape == 0 ? random_spd(300, rng, 0.5) : shape == 1 ? random_spd(1500, rng, 0.5) : grid_matrix(30, rng);
    const int n = static_cast<int>(A.rows());
    SupernodalOptions options;
    options.min_task_flops = 2e4;
    options.heavy_supernode_flops = 1e5;  // the column chunks too
    CholmodSolver cholmod, tree(false, true, options);
    cholmod.analyze(A);
    tree.analyze(A);
    EXPECT_TRUE(tree.tree());
    ASSERT_NE(tree.tree_factor(), nullptr);
    EXPECT_EQ(cholmod.tree_factor(), nullptr);
    // the stored lower triangle holds the exact nonzeros and the zeros of relaxed supernodes
    EXPECT_GE(tree.tree_factor()->factor_nonzeros(), cholmod.factor_nonzeros());
    EXPECT_LE(tree.tree_factor()->factor_nonzeros(), 2.0 * cholmod.factor_nonzeros());
    EXPECT_GT(tree.tree_factor()->tasks(), 1);
    for (int round = 0; round < 3; ++round) {
      for (Eigen::Index k = 0; k < A.nonZeros(); ++k) A.valuePtr()[k] *= 1.0 + 0.1 * round;
      ASSERT_EQ(cholmod.factorize(A), -1);
      ASSERT_EQ(tree.factorize(A), -1);
      const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, n);
      const Eigen::VectorXd xc = cholmod.solve(b), xt = tree.solve(b);
      const std::string at = "shape " + std::to_string(shape) + " round " + std::to_string(round);
      EXPECT_LT((A * xt - b).norm(), 1e-12 * b.norm()) << at;
      EXPECT_LT((xt - xc).norm(), 1e-11 * xc.norm()) << at;
    }
  }
}

// One solver analysing a small pattern, a large one (the buffer grows), the small one again
// (which reuses the buffer with the large factor's values still in it) and the large one: each
// factor and solution is bit for bit that of a solver that only ever saw that pattern.
TEST(SupernodalCholesky, ReanalysisReusingTheValueBufferGivesTheFreshFactor) {
  const auto seed = loom::test::test_seed(64);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Eigen::SparseMatrix<double> large = grid_matrix(24, rng), small = grid_matrix(17, rng);
  CholmodSolver reused(false, true);
  for (const Eigen::SparseMatrix<double>* A : {&small, &large, &small, &large}) {
    const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, A->rows());
    CholmodSolver fresh(false, true);
    fresh.analyze(*A);
    reused.analyze(*A);
    ASSERT_EQ(fresh.factorize(*A), -1);
    ASSERT_EQ(reused.factorize(*A), -1);
    const Eigen::VectorXd xf = fresh.solve(b), xr = reused.solve(b);
    EXPECT_LT((*A * xr - b).norm(), 1e-12 * b.norm()) << A->rows() << " rows";
    for (Eigen::Index i = 0; i < xf.size(); ++i) ASSERT_EQ(xr[i], xf[i]) << A->rows() << " rows, row " << i;
  }
}

// The factor and the solution do not depend on the threads or on how the subtrees are grouped
// into tasks (tree_task_flops from one supernode per task to the whole tree as one task).
TEST(SupernodalCholesky, GivesTheSameSolutionBitForBitForAnyThreadsAndTaskGrouping) {
  const auto seed = loom::test::test_seed(62);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Eigen::SparseMatrix<double> A = grid_matrix(40, rng);
  const Eigen::VectorXd b = loom::test::random_matrix<Eigen::VectorXd>(rng, A.rows());
  Eigen::VectorXd reference;
  for (const double task_flops : {1e-9, 1e4, 1e6, 1e15})
    for (const double heavy_flops : {1e3, 1e15})  // every supernode cut into column chunks, or none
    for (const int threads : {1, 2, 3}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      SupernodalOptions options;
      options.min_task_flops = task_flops;
      options.heavy_supernode_flops = heavy_flops;
      CholmodSolver tree(false, true, options);
      tree.analyze(A);
      if (task_flops < 1) {
        EXPECT_EQ(tree.tree_factor()->tasks(), tree.tree_factor()->supernodes());
      }
      if (task_flops > 1e14) {
        EXPECT_EQ(tree.tree_factor()->tasks(), 1);
      }
      if (heavy_flops < 1e4) {
        EXPECT_GT(tree.tree_factor()->chunked_supernodes(), 0);  // the chunked path runs
      }
      ASSERT_EQ(tree.factorize(A), -1);
      const Eigen::VectorXd x = tree.solve(b);
      if (reference.size() == 0) {
        reference = x;
        EXPECT_LT((A * x - b).norm(), 1e-12 * b.norm());
        continue;
      }
      for (Eigen::Index i = 0; i < x.size(); ++i)
        ASSERT_EQ(x[i], reference[i]) << "task flops " << task_flops << " heavy " << heavy_flops << " threads "
                                      << threads << " row " << i;
    }
}

TEST(SupernodalCholesky, NamesTheRowCholmodNamesForANonPositivePivot) {
  const auto seed = loom::test::test_seed(63);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  SupernodalOptions chunked;
  chunked.heavy_supernode_flops = 1e3;  // failures inside column-chunked supernodes too
  for (const int row : {0, 17, 401, 2699}) {
    Eigen::SparseMatrix<double> A = grid_matrix(30, rng);
    const double kept = A.coeff(row, row);
    A.coeffRef(row, row) = -1e3;
    CholmodSolver cholmod, tree(false, true, chunked);
    cholmod.analyze(A);
    tree.analyze(A);
    EXPECT_EQ(tree.factorize(A), cholmod.factorize(A)) << "row " << row;
    EXPECT_EQ(tree.factorize(A), row);
    expect_solver_error([&] { tree.solve(Eigen::VectorXd::Ones(A.rows())); }, "without a successful factorisation");
    A.coeffRef(row, row) = std::nan("");  // a NaN pivot is not positive either
    EXPECT_EQ(tree.factorize(A), row) << "NaN at row " << row;
    A.coeffRef(row, row) = kept;  // and the same analysis factorises the repaired matrix
    ASSERT_EQ(tree.factorize(A), -1);
    const Eigen::VectorXd b = Eigen::VectorXd::Ones(A.rows());
    EXPECT_LT((A * tree.solve(b) - b).norm(), 1e-12 * b.norm()) << "row " << row;
  }
  // the last row is in the root supernode, past its first panel
  Eigen::SparseMatrix<double> A = grid_matrix(30, rng);
  CholmodSolver tree(false, true, chunked);
  tree.analyze(A);
  EXPECT_GT(tree.tree_factor()->chunked_supernodes(), 0);
  // a 1 x 1 system
  Eigen::SparseMatrix<double> one(1, 1);
  one.insert(0, 0) = 4.0;
  one.makeCompressed();
  CholmodSolver single(false, true);
  single.analyze(one);
  ASSERT_EQ(single.factorize(one), -1);
  EXPECT_EQ(single.solve(Eigen::VectorXd::Constant(1, 2.0))[0], 0.5);
}

// Hand-made patterns that are not supernodal factors of the matrix.
TEST(SupernodalCholesky, RefusesAPatternThatIsNotASupernodalFactorNamingWhere) {
  // lower triangle of a dense 3x3 matrix, compressed columns
  const int col_start[] = {0, 3, 5, 6};
  const int row[] = {0, 1, 2, 1, 2, 2};
  auto pattern = [](std::vector<int> first, std::vector<int> start, std::vector<int> rows) {
    SupernodalPattern p;
    p.n = 3;
    p.first_column = std::move(first);
    p.row_start = std::move(start);
    p.rows = std::move(rows);
    return p;
  };
  SupernodalCholesky ok;
  ok.analyze(pattern({0, 3}, {0, 3}, {0, 1, 2}), col_start, row);
  const double value[] = {4, 1, 1, 4, 1, 4};
  ASSERT_EQ(ok.factorize(value), -1);
  EXPECT_EQ(ok.supernodes(), 1);
  EXPECT_EQ(ok.tasks(), 1);
  EXPECT_EQ(ok.factor_nonzeros(), 6.0);
  double x[] = {6, 6, 6};  // A (1, 1, 1)
  ok.solve_in_place(x);
  for (double xi : x) EXPECT_NEAR(xi, 1.0, 1e-14);
  expect_solver_error([&] { SupernodalCholesky().analyze(pattern({0, 3}, {0, 3}, {0, 2, 1}), col_start, row); },
                      "supernode 0: row 1 is 2");
  expect_solver_error([&] { SupernodalCholesky().analyze(pattern({0, 2}, {0, 2}, {0, 1}), col_start, row); },
                      "do not describe 3 columns");
  expect_solver_error(
      [&] { SupernodalCholesky().analyze(pattern({0, 1, 2, 3}, {0, 3, 4, 5}, {0, 1, 2, 1, 2}), col_start, row); },
      "supernode 0 has row 2, which its ancestor 1 lacks");
  expect_solver_error(
      [&] { SupernodalCholesky().analyze(pattern({0, 1, 3}, {0, 2, 4}, {0, 1, 1, 2}), col_start, row); },
      "entry at row 2 of column 0");
  expect_solver_error([&] { SupernodalCholesky().factorize(value); }, "factorize before analyze");
}
