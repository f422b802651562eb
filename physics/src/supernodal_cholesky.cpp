// SupernodalCholesky (supernodal_cholesky.hpp): left-looking supernodal factorisation and
// triangular solves, each supernode one node of a core::TaskTree.
#define EIGEN_DONT_PARALLELIZE  // the tree is the parallelism; Eigen's own threads would nest in it
#include "loom/physics/supernodal_cholesky.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include <Eigen/Cholesky>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"
#include "loom/physics/dense_kernels.hpp"

namespace loom::physics {

namespace {
using ConstBlock = Eigen::Map<const Eigen::MatrixXd>;

// Spare room of a newly allocated value buffer, as a fraction of the factor's size: remeshing
// changes the factor by a few percent, so the next analyses mostly fit.
constexpr double kValueSlack = 0.125;

[[noreturn]] void bad_pattern(const std::string& what) { throw SolverError("supernodal Cholesky: " + what); }

// Scratch per thread, reused across supernodes and calls.
struct Scratch {
  std::vector<int> local_row;  // global row -> row in the current supernode's block
  std::vector<int> rel;
  std::vector<double> product;
};
Scratch& scratch(int n) {
  thread_local Scratch s;
  if (static_cast<int>(s.local_row.size()) < n) s.local_row.resize(static_cast<std::size_t>(n));
  return s;
}
}  // namespace

void SupernodalCholesky::analyze(SupernodalPattern pattern, const int* a_col_start, const int* a_row,
                                 const SupernodalOptions& options) {
  analysed_ = factored_ = false;
  pattern_ = std::move(pattern);
  const SupernodalPattern& p = pattern_;
  const int n = p.n;
  const int ns = static_cast<int>(p.first_column.size()) - 1;
  if (n < 0 || ns < 0 || p.row_start.size() != p.first_column.size() || p.first_column.front() != 0 ||
      p.first_column.back() != n || p.row_start.front() != 0 || p.row_start.back() != static_cast<int>(p.rows.size()))
    bad_pattern("the supernode arrays do not describe " + std::to_string(n) + " columns");
  std::vector<int> super_of(static_cast<std::size_t>(n));
  value_start_.assign(static_cast<std::size_t>(ns) + 1, 0);
  std::vector<int> parent(static_cast<std::size_t>(ns), -1);
  lnz_ = 0;
  for (int s = 0; s < ns; ++s) {
    const int c0 = p.first_column[s], nc = p.first_column[s + 1] - c0, r0 = p.row_start[s], nr = p.row_start[s + 1] - r0;
    if (nc <= 0 || nr < nc) bad_pattern("supernode " + std::to_string(s) + " has " + std::to_string(nc) + " columns and " + std::to_string(nr) + " rows");
    for (int i = 0; i < nr; ++i) {
      const int r = p.rows[r0 + i];
      if ((i < nc && r != c0 + i) || (i >= nc && (r <= p.rows[r0 + i - 1] || r >= n)))
        bad_pattern("supernode " + std::to_string(s) + ": row " + std::to_string(i) + " is " + std::to_string(r) +
                    " (its own columns first, then increasing rows below " + std::to_string(n) + ")");
    }
    for (int j = c0; j < c0 + nc; ++j) super_of[j] = s;
    value_start_[s + 1] = value_start_[s] + static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc);
    lnz_ += static_cast<double>(nr) * nc - 0.5 * nc * (nc - 1.0);
  }
  for (int s = 0; s < ns; ++s) {
    const int nc = p.first_column[s + 1] - p.first_column[s], r0 = p.row_start[s], nr = p.row_start[s + 1] - r0;
    if (nr > nc) parent[s] = super_of[p.rows[r0 + nc]];
  }
  // Updates: the rows of d below its columns, cut at supernode boundaries. Every row of d from
  // such a run on must be a row of the target (what a symbolic factor guarantees): checked.
  std::vector<int> count(static_cast<std::size_t>(ns) + 1, 0);
  std::vector<double> weight(static_cast<std::size_t>(ns), 0.0);
  std::vector<Update> all;
  for (int d = 0; d < ns; ++d) {
    const int nc = p.first_column[d + 1] - p.first_column[d], r0 = p.row_start[d], nr = p.row_start[d + 1] - r0;
    for (int b = nc; b < nr;) {
      const int t = super_of[p.rows[r0 + b]];
      int e = b;
      while (e < nr && p.rows[r0 + e] < p.first_column[t + 1]) ++e;
      all.push_back({d, b, e});
      ++count[t + 1];
      weight[t] += 2.0 * (nr - b) * (e - b) * nc;
      b = e;
    }
  }
  update_start_.assign(count.begin(), count.end());
  for (int s = 0; s < ns; ++s) update_start_[s + 1] += update_start_[s];
  updates_.resize(all.size());
  std::vector<int> fill(update_start_.begin(), update_start_.end() - 1);
  for (const Update& u : all) updates_[fill[super_of[p.rows[p.row_start[u.d] + u.begin]]]++] = u;
  std::vector<int> mark(static_cast<std::size_t>(n), -1);
  flops_ = 0;
  for (int s = 0; s < ns; ++s) {
    const int nc = p.first_column[s + 1] - p.first_column[s], r0 = p.row_start[s], nr = p.row_start[s + 1] - r0;
    for (int i = r0; i < r0 + nr; ++i) mark[p.rows[i]] = s;
    for (int u = update_start_[s]; u < update_start_[s + 1]; ++u) {
      const Update& up = updates_[u];
      const int dr0 = p.row_start[up.d], dnr = p.row_start[up.d + 1] - dr0;
      for (int i = up.begin; i < dnr; ++i)
        if (mark[p.rows[dr0 + i]] != s)
          bad_pattern("supernode " + std::to_string(up.d) + " has row " + std::to_string(p.rows[dr0 + i]) +
                      ", which its ancestor " + std::to_string(s) + " lacks");
    }
    weight[s] += nc * (nc + 1.0) * (2.0 * nc + 1.0) / 6.0 + static_cast<double>(nr - nc) * nc * nc;
    flops_ += weight[s];
  }
  // Where each entry of A goes.
  const int nnz = a_col_start[n];
  slot_.resize(static_cast<std::size_t>(nnz));
  for (int j = 0; j < n; ++j) {
    const int s = super_of[j], r0 = p.row_start[s], nr = p.row_start[s + 1] - r0;
    const int* first = p.rows.data() + r0;
    for (int e = a_col_start[j]; e < a_col_start[j + 1]; ++e) {
      const int r = a_row[e];
      const int* at = std::lower_bound(first, first + nr, r);
      if (r < j || at == first + nr || *at != r)
        bad_pattern("the matrix has an entry at row " + std::to_string(r) + " of column " + std::to_string(j) +
                    ", which has no place in the factor's lower triangle");
      slot_[e] = value_start_[s] + static_cast<std::size_t>(j - p.first_column[s]) * nr + static_cast<std::size_t>(at - first);
    }
  }
  a_col_start_.assign(a_col_start, a_col_start + n + 1);
  if (value_start_.back() > values_capacity_) {
    values_.reset();  // the old buffer goes first: both at once could double the peak
    values_capacity_ = 0;
    const std::size_t size = value_start_.back() + static_cast<std::size_t>(kValueSlack * static_cast<double>(value_start_.back()));
    values_.reset(new double[size]);  // on bad_alloc nothing is left analysed or allocated
    values_capacity_ = size;
  }
  bad_column_.assign(static_cast<std::size_t>(ns), -1);
  weight_ = weight;
  heavy_flops_ = options.heavy_supernode_flops;
  tree_ = core::TaskTree(std::move(parent), weight, options.min_task_flops);
  analysed_ = true;
}

int SupernodalCholesky::column_chunk(int s) const {
  const int nc = pattern_.first_column[s + 1] - pattern_.first_column[s];
  return weight_[s] >= heavy_flops_ ? std::min(nc, kColumnChunk) : nc;
}

bool SupernodalCholesky::factor_supernode(int s, const double* a_value, const int* source) {
  const SupernodalPattern& p = pattern_;
  const int c0 = p.first_column[s], nc = p.first_column[s + 1] - c0, r0 = p.row_start[s], nr = p.row_start[s + 1] - r0;
  double* block = values_.get() + value_start_[s];
  std::fill(block, block + static_cast<std::size_t>(nr) * nc, 0.0);
  for (int e = a_col_start_[c0]; e < a_col_start_[c0 + nc]; ++e) values_[slot_[e]] = a_value[source ? source[e] : e];
  // A heavy supernode cuts its columns into chunks that run in parallel (each writes its own
  // columns; every entry gets the same arithmetic however the columns are cut).
  const int chunk = column_chunk(s);
  auto each_chunk = [&](int columns, const std::function<void(int, int)>& f) {
    const int count = (columns + chunk - 1) / chunk;
    if (count <= 1) {
      if (columns > 0) f(0, columns);
      return;
    }
    core::parallel_for(static_cast<std::size_t>(count),
                       [&](std::size_t c) { f(static_cast<int>(c) * chunk, std::min(columns, static_cast<int>(c + 1) * chunk)); }, 1);
  };
  // The descendants' updates, restricted to columns [lo, hi) of this supernode.
  if (update_start_[s] < update_start_[s + 1])
    each_chunk(nc, [&](int lo, int hi) {
      Scratch& w = scratch(p.n);
      for (int i = 0; i < nr; ++i) w.local_row[p.rows[r0 + i]] = i;
      for (int u = update_start_[s]; u < update_start_[s + 1]; ++u) {
        const Update& up = updates_[u];
        const int dnc = p.first_column[up.d + 1] - p.first_column[up.d], dr0 = p.row_start[up.d];
        const int dnr = p.row_start[up.d + 1] - dr0;
        const int* drows = p.rows.data() + dr0;
        const int b = static_cast<int>(std::lower_bound(drows + up.begin, drows + up.end, c0 + lo) - drows);
        const int e = static_cast<int>(std::lower_bound(drows + b, drows + up.end, c0 + hi) - drows);
        if (b == e) continue;
        const int m = dnr - b, width = e - b;
        w.product.resize(static_cast<std::size_t>(m) * width);
        const double* below = values_.get() + value_start_[up.d] + b;  // rows b.. of d, leading dimension dnr
        multiply_abt(m, width, dnc, below, dnr, below, dnr, w.product.data(), m, false);
        w.rel.resize(static_cast<std::size_t>(m));
        for (int i = 0; i < m; ++i) w.rel[i] = w.local_row[drows[b + i]];
        for (int j = 0; j < width; ++j) {
          double* column = block + static_cast<std::size_t>(drows[b + j] - c0) * nr;
          const double* c = w.product.data() + static_cast<std::size_t>(j) * m;
          for (int i = j; i < m; ++i) column[w.rel[i]] -= c[i];  // the lower part only
        }
      }
    });
  // Right-looking in panels of kPanel columns: factor the panel's diagonal block, solve for the
  // rows below it, subtract its product from the columns right of it.
  for (int jb = 0; jb < nc; jb += kPanel) {
    const int bw = std::min(kPanel, nc - jb), below = nr - jb - bw, rest = nc - jb - bw;
    double* panel = block + static_cast<std::size_t>(jb) * nr + jb;
    using Strided = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
    Strided D(panel, bw, bw, Eigen::OuterStride<>(nr));
    Eigen::Index bad = Eigen::internal::llt_inplace<double, Eigen::Lower>::unblocked(D);
    for (Eigen::Index k = 0; k < bw && bad < 0; ++k)  // Eigen refuses x <= 0; a NaN pivot passes it
      if (!std::isfinite(D(k, k))) bad = k;
    if (bad >= 0) {
      bad_column_[s] = c0 + jb + static_cast<long>(bad);
      return false;
    }
    if (below == 0) continue;
    Strided P(panel + bw, below, bw, Eigen::OuterStride<>(nr));
    D.triangularView<Eigen::Lower>().transpose().solveInPlace<Eigen::OnTheRight>(P);
    // columns jb+bw+lo .. jb+bw+hi: rows from their diagonal down
    each_chunk(rest, [&](int lo, int hi) {
      multiply_abt(below - lo, hi - lo, bw, panel + bw + lo, nr, panel + bw + lo, nr,
                   block + static_cast<std::size_t>(jb + bw + lo) * nr + jb + bw + lo, nr, true);
    });
  }
  return true;
}

int SupernodalCholesky::chunked_supernodes() const {
  int count = 0;
  for (int s = 0; s < supernodes(); ++s)
    count += column_chunk(s) < pattern_.first_column[s + 1] - pattern_.first_column[s];
  return count;
}

long SupernodalCholesky::factorize(const double* a_value, const int* source) {
  if (!analysed_) throw SolverError("supernodal Cholesky: factorize before analyze");
  factored_ = false;
  std::fill(bad_column_.begin(), bad_column_.end(), -1);
  const int bad = tree_.run_up([&](int s) { return factor_supernode(s, a_value, source); });
  if (bad >= 0) return bad_column_[bad];
  factored_ = true;
  return -1;
}

void SupernodalCholesky::solve_in_place(double* x) const {
  if (!factored_) throw SolverError("supernodal Cholesky: solve without a successful factorisation");
  const SupernodalPattern& p = pattern_;
  auto block = [&](int s) {
    return ConstBlock(values_.get() + value_start_[s], p.row_start[s + 1] - p.row_start[s], p.first_column[s + 1] - p.first_column[s]);
  };
  // L y = b: supernode s subtracts its descendants' terms from its own entries, then solves
  // with its diagonal block (the descendants' entries are final by then).
  tree_.run_up([&](int s) {
    if (update_start_[s] < update_start_[s + 1]) {
      Scratch& w = scratch(p.n);
      for (int u = update_start_[s]; u < update_start_[s + 1]; ++u) {
        const Update& up = updates_[u];
        const ConstBlock Ld = block(up.d);
        const Eigen::Map<const Eigen::VectorXd> xd(x + p.first_column[up.d], Ld.cols());
        const int width = up.end - up.begin, dr0 = p.row_start[up.d] + up.begin;
        w.product.resize(static_cast<std::size_t>(width));
        Eigen::Map<Eigen::VectorXd> t(w.product.data(), width);
        t.noalias() = Ld.middleRows(up.begin, width) * xd;
        for (int i = 0; i < width; ++i) x[p.rows[dr0 + i]] -= t[i];
      }
    }
    const ConstBlock L = block(s);
    Eigen::Map<Eigen::VectorXd> xs(x + p.first_column[s], L.cols());
    L.topRows(L.cols()).triangularView<Eigen::Lower>().solveInPlace(xs);
    return true;
  });
  // Lᵀ x = y: supernode s subtracts the terms of its rows below (its ancestors' entries, final
  // by then), then solves with its diagonal block transposed.
  tree_.run_down([&](int s) {
    const ConstBlock L = block(s);
    const int nc = static_cast<int>(L.cols()), below = static_cast<int>(L.rows()) - nc, r0 = p.row_start[s] + nc;
    Eigen::Map<Eigen::VectorXd> xs(x + p.first_column[s], nc);
    if (below > 0) {
      Scratch& w = scratch(p.n);
      w.product.resize(static_cast<std::size_t>(below));
      Eigen::Map<Eigen::VectorXd> y(w.product.data(), below);
      for (int i = 0; i < below; ++i) y[i] = x[p.rows[r0 + i]];
      xs.noalias() -= L.bottomRows(below).transpose() * y;
    }
    L.topRows(nc).triangularView<Eigen::Lower>().transpose().solveInPlace(xs);
    return true;
  });
}

}  // namespace loom::physics
