// CHOLMOD supernodal Cholesky behind a small interface (see cholmod_solver.hpp).
#include "loom/physics/cholmod_solver.hpp"

#include <cholmod.h>
#include <omp.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::physics {

namespace {
// Serialises the OpenMP parallel regions opened inside CHOLMOD for the guard's lifetime: with
// max-active-levels 0 every region is inactive and runs on the encountering thread.
class OpenMpSerial {
 public:
  explicit OpenMpSerial(bool active) : active_(active) {
    if (!active_) return;
    saved_ = omp_get_max_active_levels();
    omp_set_max_active_levels(0);
  }
  ~OpenMpSerial() {
    if (active_) omp_set_max_active_levels(saved_);
  }
  OpenMpSerial(const OpenMpSerial&) = delete;
  OpenMpSerial& operator=(const OpenMpSerial&) = delete;

 private:
  bool active_;
  int saved_ = 0;
};

// Entries per chunk of the per-step gather into the permuted matrix (a plain copy: large chunks).
constexpr std::size_t kGatherChunk = std::size_t{1} << 15;
}  // namespace

// CHOLMOD is handed the matrix already permuted. Its own path for a lower-triangular input
// with a fill-reducing ordering transposes the matrix twice into freshly allocated arrays on
// every factorisation (triu(P A Pᵀ), then its transpose); at 65k faces that was 6% of the frame,
// much of it page faults. Here the ordering is computed once per pattern, the lower triangle of
// P A Pᵀ gets a fixed pattern with a map from each of its entries to A's, and every step only
// gathers the values into it (in parallel) and factorises it under the natural ordering, the one
// case in which CHOLMOD uses its input in place. The factorisation sees the same matrix, with
// the same sorted columns, and the same supernodes as before, so its factor is the same.
struct CholmodSolver::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;  // symbolic and numeric factor of P A Pᵀ, natural ordering
  bool openmp = false;
  bool tree = false;  // numeric factor and solves by `own` (CholmodSolver's constructor)
  SupernodalOptions tree_options;
  SupernodalCholesky own;
  int n = 0;
  std::vector<int> source_outer, source_inner;  // the analysed A's pattern, checked per step
  std::vector<int> perm;              // row k of P A Pᵀ is row perm[k] of A
  std::vector<int> col_start;         // lower triangle of P A Pᵀ, compressed columns
  std::vector<int> row;
  std::vector<double> value;
  std::vector<int> source;            // value[k] = A's valuePtr()[source[k]]
  double lnz = 0, flops = 0;

  Impl() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    common.print = 0;  // library code never prints
    common.error_handler = nullptr;
  }
  ~Impl() {
    if (factor) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }
  // A view of the pattern of Eigen's compressed column storage (no copy, no values: the
  // analysis never reads them, so the caller may be writing them meanwhile), lower triangle used.
  static cholmod_sparse pattern_view(const Eigen::SparseMatrix<double>& A) {
    return view(A.rows(), A.nonZeros(), A.outerIndexPtr(), A.innerIndexPtr(), nullptr);
  }
  // Sorted compressed columns, lower triangle; x null: a pattern without values.
  static cholmod_sparse view(Eigen::Index n, Eigen::Index nnz, const int* p, const int* i, const double* x) {
    cholmod_sparse s{};
    s.nrow = s.ncol = static_cast<std::size_t>(n);
    s.nzmax = static_cast<std::size_t>(nnz);
    s.p = const_cast<int*>(p);
    s.i = const_cast<int*>(i);
    s.x = const_cast<double*>(x);
    s.stype = -1;
    s.itype = CHOLMOD_INT;
    s.xtype = x ? CHOLMOD_REAL : CHOLMOD_PATTERN;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }
  cholmod_sparse permuted() const {
    return view(n, static_cast<Eigen::Index>(row.size()), col_start.data(), row.data(), value.data());
  }
  void check(const char* what) const {
    if (common.status < CHOLMOD_OK)
      throw SolverError(std::string("CHOLMOD ") + what + " failed (status " + std::to_string(common.status) + ")");
  }
  void free_factor() {
    if (factor) cholmod_free_factor(&factor, &common);
  }
  // The simplicial symbolic analysis of `s` under the current ordering settings (the ordering
  // does not depend on the supernodes); returns its permutation. user_perm: a given ordering.
  std::vector<int> permutation_of(cholmod_sparse& s, int* user_perm, const char* what) {
    common.nmethods = 1;
    common.postorder = 1;
    common.supernodal = CHOLMOD_SIMPLICIAL;
    cholmod_factor* f = user_perm ? cholmod_analyze_p(&s, user_perm, nullptr, 0, &common) : cholmod_analyze(&s, &common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    if (common.status < CHOLMOD_OK || !f) {
      if (f) cholmod_free_factor(&f, &common);
      check(what);
      throw SolverError(std::string("CHOLMOD ") + what + " failed");
    }
    const int* p = static_cast<const int*>(f->Perm);
    std::vector<int> out(p, p + f->n);
    cholmod_free_factor(&f, &common);
    return out;
  }
  // The lower pattern of the graph of A's groups of `block` rows and columns: groups g and h are
  // joined when A (its lower triangle) has an entry in block (g, h).
  static void group_pattern(const Eigen::SparseMatrix<double>& A, int block, std::vector<int>& p, std::vector<int>& i) {
    const int groups = static_cast<int>(A.rows()) / block;
    const int* ap = A.outerIndexPtr();
    const int* ai = A.innerIndexPtr();
    std::vector<int> seen(static_cast<std::size_t>(groups), -1);
    p.assign(static_cast<std::size_t>(groups) + 1, 0);
    i.clear();
    for (int g = 0; g < groups; ++g) {
      const std::size_t first = i.size();
      for (int c = block * g; c < block * (g + 1); ++c)
        for (int k = ap[c]; k < ap[c + 1]; ++k) {
          const int h = ai[k] / block;
          if (ai[k] < c || h < g || seen[static_cast<std::size_t>(h)] == g) continue;
          seen[static_cast<std::size_t>(h)] = g;
          i.push_back(h);
        }
      std::sort(i.begin() + static_cast<std::ptrdiff_t>(first), i.end());
      p[static_cast<std::size_t>(g) + 1] = static_cast<int>(i.size());
    }
  }
  // Nested dissection (METIS on the graph, constrained minimum degree inside, then CHOLMOD's
  // postorder): on cloth meshes it leaves 10-25% fewer flops than AMD (80x80 hanging sheet:
  // 7.0e8 against 9.1e8). With block > 1 (a vertex's three coordinates) the ordering is computed
  // on the graph of the groups, with block² times fewer edges, and expanded to each group's rows;
  // the final permutation is CHOLMOD's postorder of that one.
  void order(const Eigen::SparseMatrix<double>& A, int block) {
    cholmod_sparse s = pattern_view(A);
    common.method[0].ordering = CHOLMOD_NESDIS;
    if (block == 1) {
      perm = permutation_of(s, nullptr, "ordering");
      return;
    }
    std::vector<int> gp, gi;
    group_pattern(A, block, gp, gi);
    const int groups = n / block;
    cholmod_sparse g = view(groups, static_cast<Eigen::Index>(gi.size()), gp.data(), gi.data(), nullptr);
    const std::vector<int> group_perm = permutation_of(g, nullptr, "ordering");
    std::vector<int> expanded(static_cast<std::size_t>(n));
    for (int k = 0; k < groups; ++k)
      for (int c = 0; c < block; ++c)
        expanded[static_cast<std::size_t>(block * k + c)] = block * group_perm[static_cast<std::size_t>(k)] + c;
    common.method[0].ordering = CHOLMOD_GIVEN;
    perm = permutation_of(s, expanded.data(), "ordering");
  }
  // The lower triangle of P A Pᵀ from A's lower triangle (entries above A's diagonal are not
  // read, as CHOLMOD would not read them), columns sorted by row, and each entry's source.
  void build_permuted_pattern(const Eigen::SparseMatrix<double>& A) {
    std::vector<int> inverse(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) inverse[static_cast<std::size_t>(perm[static_cast<std::size_t>(k)])] = k;
    const int* ap = A.outerIndexPtr();
    const int* ai = A.innerIndexPtr();
    col_start.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int c = 0; c < n; ++c)
      for (int k = ap[c]; k < ap[c + 1]; ++k)
        if (ai[k] >= c) ++col_start[static_cast<std::size_t>(std::min(inverse[ai[k]], inverse[c])) + 1];
    for (int c = 0; c < n; ++c) col_start[c + 1] += col_start[c];
    const std::size_t nnz = static_cast<std::size_t>(col_start[n]);
    std::vector<std::pair<int, int>> entries(nnz);  // (row, source) per column slot
    std::vector<int> fill(col_start.begin(), col_start.end() - 1);
    for (int c = 0; c < n; ++c)
      for (int k = ap[c]; k < ap[c + 1]; ++k) {
        if (ai[k] < c) continue;
        const int i = inverse[ai[k]], j = inverse[c];
        entries[static_cast<std::size_t>(fill[std::min(i, j)]++)] = {std::max(i, j), k};
      }
    row.resize(nnz);
    source.resize(nnz);
    value.assign(tree ? 0 : nnz, 0.0);  // the tree reads A's values in place
    for (int c = 0; c < n; ++c) {
      const auto first = entries.begin() + col_start[c], last = entries.begin() + col_start[c + 1];
      std::sort(first, last);  // rows are distinct within a column: A is compressed
      for (auto it = first; it != last; ++it) {
        const auto k = static_cast<std::size_t>(it - entries.begin());
        row[k] = it->first;
        source[k] = it->second;
      }
    }
  }
  // The supernodal symbolic factorisation of P A Pᵀ under the natural ordering, unpostordered:
  // its elimination tree is already postordered by the ordering above.
  void analyze_permuted() {
    cholmod_sparse s = view(n, static_cast<Eigen::Index>(row.size()), col_start.data(), row.data(), nullptr);
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_NATURAL;
    common.postorder = 0;
    factor = cholmod_analyze(&s, &common);
    common.postorder = 1;
    check("analysis");
    if (!factor) throw SolverError("CHOLMOD analysis failed");
    lnz = common.lnz;
    flops = common.fl;
  }
  // CHOLMOD's supernodal symbolic factor as SupernodalCholesky's pattern.
  void analyze_own() {
    if (!factor->is_super) throw SolverError("CHOLMOD analysis gave a simplicial factor; the tree factorisation needs supernodes");
    if (factor->ordering != CHOLMOD_NATURAL)  // the copy is already permuted: its rows are L's
      throw SolverError("CHOLMOD analysis of the permuted copy did not keep its natural ordering");
    const auto* super = static_cast<const int*>(factor->super);
    const auto* pi = static_cast<const int*>(factor->pi);
    const auto* s = static_cast<const int*>(factor->s);
    const std::size_t ns = factor->nsuper;
    SupernodalPattern p;
    p.n = n;
    p.first_column.assign(super, super + ns + 1);
    p.row_start.assign(pi, pi + ns + 1);
    p.rows.assign(s, s + pi[ns]);
    own.analyze(std::move(p), col_start.data(), row.data(), tree_options);
  }
};

CholmodSolver::CholmodSolver(bool openmp, bool tree, const SupernodalOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->openmp = openmp;
  impl_->tree = tree;
  impl_->tree_options = options;
}
CholmodSolver::~CholmodSolver() = default;

void CholmodSolver::analyze(const Eigen::SparseMatrix<double>& A, int block) {
  if (!A.isCompressed() || A.rows() != A.cols()) throw SolverError("CHOLMOD: the matrix must be square and compressed");
  if (block < 1 || A.rows() % block != 0)
    throw SolverError("CHOLMOD: a matrix of size " + std::to_string(A.rows()) + " cannot be ordered in groups of " +
                      std::to_string(block));
  Impl& m = *impl_;
  m.free_factor();
  m.lnz = m.flops = 0;
  m.n = static_cast<int>(A.rows());
  const OpenMpSerial serial(!m.openmp);
  m.order(A, block);
  m.build_permuted_pattern(A);
  m.analyze_permuted();
  if (m.tree) {
    try {
      m.analyze_own();
    } catch (...) {
      m.free_factor();  // not analysed: no stale pattern may be factorised
      throw;
    }
  }
  m.source_outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.outerSize() + 1);
  m.source_inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
}

bool CholmodSolver::analyzed() const { return impl_->factor != nullptr; }
bool CholmodSolver::openmp() const { return impl_->openmp; }
bool CholmodSolver::tree() const { return impl_->tree; }
const SupernodalOptions& CholmodSolver::tree_options() const { return impl_->tree_options; }
const SupernodalCholesky* CholmodSolver::tree_factor() const {
  return impl_->tree && impl_->factor && impl_->own.analyzed() ? &impl_->own : nullptr;
}

long CholmodSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  Impl& m = *impl_;
  if (!m.factor) throw SolverError("CHOLMOD: factorize before analyze");
  if (!A.isCompressed() || A.rows() != m.n || A.cols() != m.n || A.nonZeros() != static_cast<Eigen::Index>(m.source_inner.size()))
    throw SolverError("CHOLMOD: the matrix is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) + " with " +
                      std::to_string(A.nonZeros()) + " stored entries; the analysed pattern is " +
                      std::to_string(m.n) + "x" + std::to_string(m.n) + " with " +
                      std::to_string(m.source_inner.size()));
  // the same count of entries in other places would gather values into the wrong slots
  if (!std::equal(m.source_outer.begin(), m.source_outer.end(), A.outerIndexPtr()) ||
      !std::equal(m.source_inner.begin(), m.source_inner.end(), A.innerIndexPtr()))
    throw SolverError("CHOLMOD: the matrix's sparsity pattern is not the analysed one (same size and count of "
                      "entries, other places)");
  const double* ax = A.valuePtr();
  if (m.tree) {  // reads A's values in place, through the copy's map
    const long k = m.own.factorize(ax, m.source.data());  // column of the permuted matrix
    return k < 0 ? -1 : m.perm[static_cast<std::size_t>(k)];
  }
  core::parallel_for(m.value.size(), [&](std::size_t k) { m.value[k] = ax[m.source[k]]; }, kGatherChunk);
  cholmod_sparse s = m.permuted();
  {
    const OpenMpSerial serial(!m.openmp);
    cholmod_factorize(&s, m.factor, &m.common);
  }
  if (m.common.status == CHOLMOD_NOT_POSDEF) {
    const std::size_t k = m.factor->minor;  // column of the permuted matrix
    return k < m.perm.size() ? m.perm[k] : static_cast<long>(k);
  }
  m.check("factorisation");
  return -1;
}

Eigen::VectorXd CholmodSolver::solve(const Eigen::VectorXd& b) const {
  const Impl& m = *impl_;
  if (!m.factor) throw SolverError("CHOLMOD: solve before factorize");
  if (b.size() != m.n)
    throw SolverError("CHOLMOD: right-hand side of size " + std::to_string(b.size()) + " for a system of size " +
                      std::to_string(m.n));
  Eigen::VectorXd pb(m.n);
  for (int k = 0; k < m.n; ++k) pb[k] = b[m.perm[static_cast<std::size_t>(k)]];
  Eigen::VectorXd out(m.n);
  if (m.tree) {
    m.own.solve_in_place(pb.data());
    for (int k = 0; k < m.n; ++k) out[m.perm[static_cast<std::size_t>(k)]] = pb[k];
    return out;
  }
  cholmod_dense d{};
  d.nrow = static_cast<std::size_t>(m.n);
  d.ncol = 1;
  d.nzmax = d.nrow;
  d.d = d.nrow;
  d.x = pb.data();
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = nullptr;
  {
    const OpenMpSerial serial(!m.openmp);
    x = cholmod_solve(CHOLMOD_A, m.factor, &d, &impl_->common);
  }
  m.check("solve");
  if (!x) throw SolverError("CHOLMOD solve failed");
  const double* px = static_cast<const double*>(x->x);
  for (int k = 0; k < m.n; ++k) out[m.perm[static_cast<std::size_t>(k)]] = px[k];
  cholmod_free_dense(&x, &impl_->common);
  return out;
}

double CholmodSolver::factor_nonzeros() const { return impl_->lnz; }
double CholmodSolver::factor_flops() const { return impl_->flops; }

}  // namespace loom::physics
