#pragma once
// Supernodal Cholesky factorisation A = L Lᵀ of a symmetric positive-definite matrix that is
// already in its fill-reducing order, with the numeric factorisation and both triangular solves
// run in parallel over the supernodal elimination tree (core::TaskTree).
//
// The symbolic structure (supernodes and their row patterns) is given, for instance by CHOLMOD's
// analysis (CholmodSolver). Each supernode's block of L is dense, column-major, its own columns'
// rows first. The factorisation is left-looking: a supernode gathers its columns of A, subtracts
// the updates of the descendants whose rows reach its columns (in increasing order of
// descendant), then factorises its diagonal block and solves for the rows below it. A supernode
// writes only its own block and reads only its descendants', so L is the same bit for bit for any
// number of threads. The dense kernels are reentrant, unlike the serial BLAS CHOLMOD runs on: the
// updates' products are multiply_abt (dense_kernels.hpp), the diagonal blocks and triangular
// solves Eigen's.
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "loom/core/task_tree.hpp"

namespace loom::physics {

// The symbolic factor: supernode s owns columns [first_column[s], first_column[s + 1]) and the
// rows rows[row_start[s] .. row_start[s + 1]), ascending, its own columns first.
struct SupernodalPattern {
  int n = 0;
  std::vector<int> first_column;
  std::vector<int> row_start;
  std::vector<int> rows;
};

// How the work is cut into tasks (the factor does not depend on it, only the time).
struct SupernodalOptions {
  double min_task_flops = 2e5;  // subtrees with fewer flops run as one task (about 1 µs to schedule)
  // supernodes with at least this many flops cut their columns into chunks run in parallel
  double heavy_supernode_flops = 4e6;
};

class SupernodalCholesky {
 public:
  // Columns per panel of a supernode's own factorisation (its trailing updates are products of
  // this depth; a fixed constant, since it sets the order of the arithmetic), and per parallel
  // chunk of a heavy supernode (any value gives the same factor).
  static constexpr int kPanel = 32;
  static constexpr int kColumnChunk = 32;

  // Checks the pattern and prepares the tree, the update lists and where each entry of A goes.
  // a_col_start / a_row: A's lower triangle in compressed columns (n + 1 and a_col_start[n]
  // entries), in the pattern's order. An entry that the pattern has no place for, or a pattern
  // that is not a supernodal factor (unsorted rows, a supernode whose first rows are not its
  // columns), is a SolverError naming the column or supernode.
  void analyze(SupernodalPattern pattern, const int* a_col_start, const int* a_row, const SupernodalOptions& options = {});
  bool analyzed() const { return analysed_; }
  int size() const { return pattern_.n; }
  int supernodes() const { return static_cast<int>(pattern_.first_column.size()) - 1; }
  int tasks() const { return tree_.tasks(); }
  // Supernodes whose columns are cut into more than one parallel chunk.
  int chunked_supernodes() const;
  // Entries of L's lower triangle as stored (with the explicit zeros of relaxed supernodes) and
  // the flops of a factorisation.
  double factor_nonzeros() const { return lnz_; }
  double factor_flops() const { return flops_; }

  // Numeric factorisation with A's values: entry e of the analysed pattern is a_value[e], or
  // a_value[source[e]] with `source` (values read in place from another layout). Returns -1, or
  // the column (in the pattern's order) whose pivot is not positive (or not a number) in the
  // lowest failing supernode, the one a serial factorisation would stop at; the factor is then
  // unusable until a factorisation succeeds.
  long factorize(const double* a_value, const int* source = nullptr);
  // x <- A⁻¹ x with the last factorisation, if it succeeded (x has n entries; else SolverError).
  void solve_in_place(double* x) const;

 private:
  struct Update {  // descendant d's rows [begin, end) of its row list fall in this supernode's columns
    int d, begin, end;
  };
  SupernodalPattern pattern_;
  bool analysed_ = false;
  bool factored_ = false;
  std::vector<std::size_t> value_start_;  // supernode s's block: values_[value_start_[s] ..]
  // The factor's values, uninitialised and kept across analyses: a new pattern reuses the buffer
  // when it fits (one after a remesh mostly does: it is allocated with kValueSlack to spare), so
  // an analysis costs no serial zero fill and no fresh page faults. Every block is zeroed by
  // its own factorisation before it is used.
  std::unique_ptr<double[]> values_;
  std::size_t values_capacity_ = 0;
  std::vector<int> update_start_;
  std::vector<Update> updates_;  // per supernode, increasing d
  std::vector<std::size_t> slot_;  // A's entry e goes to values_[slot_[e]]
  std::vector<int> a_col_start_;
  std::vector<double> weight_;   // per supernode: its flops
  double heavy_flops_ = 0;
  std::vector<long> bad_column_;  // per supernode: the column whose pivot failed, or -1
  core::TaskTree tree_;
  double lnz_ = 0, flops_ = 0;

  bool factor_supernode(int s, const double* a_value, const int* source);
  // Columns per parallel chunk of supernode s: kColumnChunk when it is heavy, else all of them.
  int column_chunk(int s) const;
};

}  // namespace loom::physics
