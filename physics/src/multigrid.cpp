// Smoothed-aggregation multigrid, per-values half: Galerkin operators, block Gauss-Seidel
// smoother, the symmetric V-cycle and preconditioned CG (physics/multigrid.hpp).
#include "loom/physics/multigrid.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

void Multigrid::build_smoother(int l) {
  MultigridLevel& L = levels_[l];
  if (L.blocks.outer.empty()) L.blocks.build(level_matrix(l), L.block);
  else L.blocks.fill(level_matrix(l));
  L.blocks.invert_diagonal(L.diag_inverse);
}

void Multigrid::finish() {
  const int last = num_levels() - 1;
  for (int l = 0; l < last; ++l) build_smoother(l);
  if (!analysed_) {  // the coarsest pattern is fixed between setups
    coarse_solver_.analyzePattern(level_matrix(last));
    analysed_ = true;
  }
  coarse_solver_.factorize(level_matrix(last));
  if (coarse_solver_.info() != Eigen::Success)
    throw SolverError("multigrid: factorisation of the coarsest operator (" + std::to_string(level_matrix(last).rows()) +
                      " unknowns, level " + std::to_string(last) + ") failed");
}

void Multigrid::update(const SparseMatrixD& A) {
  if (!ready() || A.rows() != fine_->rows())
    throw SolverError("multigrid: update without a setup for a matrix of this size");
  fine_ = &A;
  for (int l = 0; l + 1 < num_levels(); ++l) galerkin_numeric(l);
  finish();
}

void Multigrid::vcycle(int l) {
  MultigridLevel& L = levels_[l];
  if (l + 1 == num_levels()) {
    L.x = coarse_solver_.solve(L.b);
    return;
  }
  for (int s = 0; s < params_.smoother_sweeps; ++s) L.blocks.gauss_seidel(L.diag_inverse, L.b, L.x, true, s == 0);
  L.blocks.multiply(L.x, L.r);
  L.r = L.b - L.r;
  levels_[l + 1].b = L.P.transpose() * L.r;
  vcycle(l + 1);
  L.x += L.R.transpose() * levels_[l + 1].x;  // P x_c, as gathers
  // the adjoint of the pre-smoother keeps the cycle symmetric
  for (int s = 0; s < params_.smoother_sweeps; ++s) L.blocks.gauss_seidel(L.diag_inverse, L.b, L.x, false);
}

void Multigrid::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
  if (!ready()) throw SolverError("multigrid: apply before setup");
  levels_[0].b = r;
  vcycle(0);
  z = levels_[0].x;
}

double Multigrid::operator_complexity() const {
  double total = 0;
  for (int l = 0; l < num_levels(); ++l) total += static_cast<double>(level_matrix(l).nonZeros());
  return total / static_cast<double>(level_matrix(0).nonZeros());
}

PcgResult pcg_solve(const SparseMatrixD& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, Multigrid& M,
                    double tolerance, int max_iterations) {
  PcgResult res;
  const double bnorm = b.norm();
  if (x.size() != b.size()) x.setZero(b.size());
  if (bnorm == 0) {
    x.setZero();
    res.converged = true;
    return res;
  }
  const double threshold = tolerance * bnorm;
  Eigen::VectorXd r = b - A * x;
  res.relative_residual = r.norm() / bnorm;
  if (r.norm() <= threshold) {
    res.converged = true;
    return res;
  }
  Eigen::VectorXd z, q;
  M.apply(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  while (res.iterations < max_iterations) {
    q.noalias() = A.transpose() * p;  // A symmetric: the transposed product gathers
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    ++res.iterations;
    const double rnorm = r.norm();
    res.relative_residual = rnorm / bnorm;
    if (rnorm <= threshold) {
      res.converged = true;
      break;
    }
    M.apply(r, z);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return res;
}

}  // namespace loom::physics
