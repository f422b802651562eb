#pragma once
// Supernodal sparse Cholesky (CHOLMOD, SuiteSparse) for the implicit step's symmetric
// positive-definite system (METHOD.md §4). The symbolic analysis (fill-reducing ordering and
// supernode structure) depends only on the sparsity pattern, so it is done once per pattern
// (after a remesh); each step refactors numerically. CHOLMOD's headers stay in the .cpp.
#include <memory>

#include <Eigen/Sparse>

#include "loom/physics/supernodal_cholesky.hpp"

namespace loom::physics {

class CholmodSolver {
 public:
  // openmp false: CHOLMOD's OpenMP parallel regions run on the calling thread (the OpenMP
  // max-active-levels setting is 0 during each call and restored after it).
  // tree: the numeric factorisation and the solves are SupernodalCholesky's (parallel over the
  // supernodal tree, cut into tasks as `options` say) on CHOLMOD's analysis.
  explicit CholmodSolver(bool openmp = false, bool tree = false, const SupernodalOptions& options = {});
  ~CholmodSolver();
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  // Symbolic analysis of A's pattern (square, compressed; the lower triangle is read). With
  // block > 1, A's rows and columns come in groups of `block` (a vertex's three coordinates) and
  // the fill-reducing ordering is computed on the graph of the groups (faster; groups whose
  // diagonal blocks are dense stay together). Either way the analysis orders A, then analyses the
  // permuted copy that every factorisation uses (two CHOLMOD analyses per pattern). Only A's
  // pattern is read, never its values, so another thread may be assembling them meanwhile.
  // Throws SolverError when CHOLMOD fails or the size is not a multiple of block.
  void analyze(const Eigen::SparseMatrix<double>& A, int block = 1);
  bool analyzed() const;
  bool openmp() const;
  bool tree() const;
  const SupernodalOptions& tree_options() const;
  // The tree factorisation (tree on and analysed), else null.
  const SupernodalCholesky* tree_factor() const;
  // Numeric factorisation A = L Lᵀ with the analysed pattern (another pattern is a SolverError).
  // Returns -1 on success, else the
  // row of A (its own numbering) at which A was found not positive definite.
  long factorize(const Eigen::SparseMatrix<double>& A);
  // Solves A x = b with the last successful factorisation.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
  // Nonzeros of L and floating-point operations of the factorisation (from the analysis).
  double factor_nonzeros() const;
  double factor_flops() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace loom::physics
