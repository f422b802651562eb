#pragma once
// Random sparse SPD matrices and the SolverError expectation shared by the sparse solver tests.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Sparse>

#include "loom/core/errors.hpp"

namespace loom::test {

// A random sparse SPD matrix: a 1-D Laplacian-like band plus random couplings, diagonally dominant.
inline Eigen::SparseMatrix<double> random_spd(int n, std::mt19937_64& rng, double shift) {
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

// f() throws a SolverError whose message contains `part`.
template <class F>
void expect_solver_error(F&& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no SolverError; expected one naming \"" << part << "\"";
  } catch (const loom::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

}  // namespace loom::test
