// Smoothed-aggregation multigrid, per-values half: Galerkin operators, block Gauss-Seidel
// smoother, the symmetric V-cycle and preconditioned CG (physics/multigrid.hpp).
#include "loom/physics/multigrid.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

namespace {
template <int B>
void invert_diagonal_blocks(const SparseMatrixD& A, std::vector<double>& out) {
  const int n = static_cast<int>(A.cols()) / B;
  out.resize(static_cast<std::size_t>(n) * B * B);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, B, B> D = Eigen::Matrix<double, B, B>::Zero();
    for (int c = 0; c < B; ++c)
      for (SparseMatrixD::InnerIterator it(A, i * B + c); it; ++it) {
        const Eigen::Index r = it.row() - i * B;
        if (r >= 0 && r < B) D(r, c) = it.value();
      }
    Eigen::Map<Eigen::Matrix<double, B, B>>(out.data() + static_cast<std::size_t>(i) * B * B) = D.inverse();
  }
}

// One block Gauss-Seidel sweep, x_i += A_ii⁻¹ (b - A x)_i node by node, forward or backward.
// Row i of the symmetric A is read as its column i.
template <int B>
void gauss_seidel(const SparseMatrixD& A, const std::vector<double>& dinv, const Eigen::VectorXd& b,
                  Eigen::VectorXd& x, bool forward) {
  const int n = static_cast<int>(A.cols()) / B;
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (int s = 0; s < n; ++s) {
    const int i = forward ? s : n - 1 - s;
    Eigen::Matrix<double, B, 1> r;
    for (int c = 0; c < B; ++c) {
      const int col = i * B + c;
      // four partial sums: the dot product is latency-bound otherwise
      double acc[4] = {0, 0, 0, 0};
      int p = outer[col];
      const int end = outer[col + 1];
      for (; p + 3 < end; p += 4) {
        acc[0] += val[p] * x[inner[p]];
        acc[1] += val[p + 1] * x[inner[p + 1]];
        acc[2] += val[p + 2] * x[inner[p + 2]];
        acc[3] += val[p + 3] * x[inner[p + 3]];
      }
      for (; p < end; ++p) acc[0] += val[p] * x[inner[p]];
      r[c] = b[col] - ((acc[0] + acc[1]) + (acc[2] + acc[3]));
    }
    x.segment<B>(i * B) += Eigen::Map<const Eigen::Matrix<double, B, B>>(dinv.data() + static_cast<std::size_t>(i) * B * B) * r;
  }
}

void smooth(int block, const SparseMatrixD& A, const std::vector<double>& dinv, const Eigen::VectorXd& b,
            Eigen::VectorXd& x, bool forward) {
  if (block == 3) gauss_seidel<3>(A, dinv, b, x, forward);
  else gauss_seidel<6>(A, dinv, b, x, forward);
}
}  // namespace

void Multigrid::build_smoother(int l) {
  MultigridLevel& L = levels_[l];
  if (L.block == 3) invert_diagonal_blocks<3>(level_matrix(l), L.diag_inverse);
  else if (L.block == 6) invert_diagonal_blocks<6>(level_matrix(l), L.diag_inverse);
  else throw SolverError("multigrid: unsupported block size " + std::to_string(L.block));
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
  const SparseMatrixD& A = level_matrix(l);
  if (l + 1 == num_levels()) {
    L.x = coarse_solver_.solve(L.b);
    return;
  }
  L.x.setZero(A.rows());
  for (int s = 0; s < params_.smoother_sweeps; ++s) smooth(L.block, A, L.diag_inverse, L.b, L.x, true);
  L.r = L.b - A.transpose() * L.x;  // = A x (symmetric); the transposed product gathers instead of scattering
  levels_[l + 1].b = L.P.transpose() * L.r;
  vcycle(l + 1);
  L.x += L.R.transpose() * levels_[l + 1].x;  // P x_c, as gathers
  // the adjoint of the pre-smoother keeps the cycle symmetric
  for (int s = 0; s < params_.smoother_sweeps; ++s) smooth(L.block, A, L.diag_inverse, L.b, L.x, false);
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
