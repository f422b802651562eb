// Smoothed-aggregation multigrid: level operators stored by dense blocks (3x3 on the vertex
// level, 6x6 on coarse levels with rotations) for the smoother and the residual, which are the
// V-cycle's inner loops (physics/multigrid.hpp). One index per block instead of per entry, and
// fixed-size block products.
#include <Eigen/Dense>
#include <algorithm>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/physics/multigrid.hpp"

namespace loom::physics {

namespace {
template <int B>
using Block = Eigen::Matrix<double, B, B>;

template <int B>
void multiply_blocks(const BlockMatrix& M, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const int n = static_cast<int>(M.outer.size()) - 1;
  y.resize(static_cast<Eigen::Index>(n) * B);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, B, 1> acc = Eigen::Matrix<double, B, 1>::Zero();
    for (int p = M.outer[i]; p < M.outer[i + 1]; ++p)  // (A x)_i = Σ_j A_jiᵀ x_j
      acc.noalias() += Eigen::Map<const Block<B>>(M.values.data() + static_cast<std::size_t>(p) * B * B).transpose() *
                       x.segment<B>(static_cast<Eigen::Index>(M.nodes[p]) * B);
    y.segment<B>(static_cast<Eigen::Index>(i) * B) = acc;
  }
}

template <int B>
void gauss_seidel_blocks(const BlockMatrix& M, const std::vector<double>& dinv, const Eigen::VectorXd& b,
                         Eigen::VectorXd& x, bool forward, bool from_zero) {
  const int n = static_cast<int>(M.outer.size()) - 1;
  if (from_zero) x.setZero(static_cast<Eigen::Index>(n) * B);
  for (int s = 0; s < n; ++s) {
    const int i = forward ? s : n - 1 - s;
    Eigen::Matrix<double, B, 1> r = b.segment<B>(static_cast<Eigen::Index>(i) * B);
    // from zero, the nodes not yet visited contribute nothing (neighbours are ascending)
    const int end = from_zero && forward ? static_cast<int>(std::upper_bound(M.nodes.data() + M.outer[i],
                                                                             M.nodes.data() + M.outer[i + 1], i) -
                                                            M.nodes.data())
                                         : M.outer[i + 1];
    for (int p = M.outer[i]; p < end; ++p)
      r.noalias() -= Eigen::Map<const Block<B>>(M.values.data() + static_cast<std::size_t>(p) * B * B).transpose() *
                     x.segment<B>(static_cast<Eigen::Index>(M.nodes[p]) * B);
    x.segment<B>(static_cast<Eigen::Index>(i) * B) +=
        Eigen::Map<const Block<B>>(dinv.data() + static_cast<std::size_t>(i) * B * B) * r;
  }
}

template <int B>
void invert_diagonal_blocks(const BlockMatrix& M, std::vector<double>& out) {
  const int n = static_cast<int>(M.outer.size()) - 1;
  out.resize(static_cast<std::size_t>(n) * B * B);
  for (int i = 0; i < n; ++i) {
    const int* b = M.nodes.data() + M.outer[i];
    const int* e = M.nodes.data() + M.outer[i + 1];
    const int* d = std::lower_bound(b, e, i);
    if (d == e || *d != i) throw SolverError("multigrid: node " + std::to_string(i) + " has no diagonal block");
    const std::size_t p = static_cast<std::size_t>(d - M.nodes.data());
    Eigen::Map<Block<B>>(out.data() + static_cast<std::size_t>(i) * B * B) =
        Eigen::Map<const Block<B>>(M.values.data() + p * B * B).inverse();
  }
}
}  // namespace

void BlockMatrix::build(const SparseMatrixD& A, int block_size) {
  if (block_size != 3 && block_size != 6)
    throw SolverError("multigrid: unsupported block size " + std::to_string(block_size));
  block = block_size;
  const int n = static_cast<int>(A.cols()) / block;
  outer.assign(n + 1, 0);
  nodes.clear();
  std::vector<int> stamp(n, -1);
  for (int i = 0; i < n; ++i) {
    const std::size_t begin = nodes.size();
    for (int c = 0; c < block; ++c)
      for (SparseMatrixD::InnerIterator it(A, i * block + c); it; ++it) {
        const int j = static_cast<int>(it.row()) / block;
        if (stamp[j] != i) stamp[j] = i, nodes.push_back(j);
      }
    std::sort(nodes.begin() + static_cast<std::ptrdiff_t>(begin), nodes.end());
    outer[i + 1] = static_cast<int>(nodes.size());
  }
  // the value slot of every stored entry (row r, column c) in block (r / B, c / B) of column c / B
  slot.resize(A.nonZeros());
  std::vector<int> where(n, -1);
  for (int i = 0; i < n; ++i) {
    for (int p = outer[i]; p < outer[i + 1]; ++p) where[nodes[p]] = p;
    for (int c = 0; c < block; ++c) {
      const int col = i * block + c;
      for (int k = A.outerIndexPtr()[col]; k < A.outerIndexPtr()[col + 1]; ++k) {
        const int r = A.innerIndexPtr()[k];
        slot[k] = where[r / block] * block * block + c * block + r % block;
      }
    }
  }
  values.assign(nodes.size() * static_cast<std::size_t>(block) * block, 0.0);  // padding stays zero
  fill(A);
}

void BlockMatrix::fill(const SparseMatrixD& A) {
  const double* v = A.valuePtr();
  for (std::size_t k = 0; k < slot.size(); ++k) values[slot[k]] = v[k];
}

void BlockMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  if (block == 3) multiply_blocks<3>(*this, x, y);
  else multiply_blocks<6>(*this, x, y);
}

void BlockMatrix::gauss_seidel(const std::vector<double>& dinv, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                               bool forward, bool from_zero) const {
  if (block == 3) gauss_seidel_blocks<3>(*this, dinv, b, x, forward, from_zero);
  else gauss_seidel_blocks<6>(*this, dinv, b, x, forward, from_zero);
}

void BlockMatrix::invert_diagonal(std::vector<double>& out) const {
  if (block == 3) invert_diagonal_blocks<3>(*this, out);
  else invert_diagonal_blocks<6>(*this, out);
}

}  // namespace loom::physics
