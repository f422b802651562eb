// Smoothed-aggregation multigrid: the Galerkin coarse operator A_c = R A P (R = Pᵀ) with the
// patterns of A P and A_c computed once per setup and only the values recomputed per update
// (physics/multigrid.hpp). Column j of A P is accumulated densely and immediately restricted to
// the upper triangle of column j of A_c; the lower triangle is mirrored.
#include <algorithm>

#include "loom/physics/multigrid.hpp"

namespace loom::physics {

namespace {
// Pattern of the product X Y of two column-major matrices (sorted row indices per column).
void product_pattern(const SparseMatrixD& X, const SparseMatrixD& Y, std::vector<int>& outer,
                     std::vector<int>& inner) {
  const int cols = static_cast<int>(Y.cols());
  outer.assign(cols + 1, 0);
  inner.clear();
  std::vector<int> stamp(X.rows(), -1);
  for (int j = 0; j < cols; ++j) {
    const std::size_t begin = inner.size();
    for (SparseMatrixD::InnerIterator y(Y, j); y; ++y)
      for (SparseMatrixD::InnerIterator x(X, y.row()); x; ++x) {
        const int k = static_cast<int>(x.row());
        if (stamp[k] != j) stamp[k] = j, inner.push_back(k);
      }
    std::sort(inner.begin() + static_cast<std::ptrdiff_t>(begin), inner.end());
    outer[j + 1] = static_cast<int>(inner.size());
  }
}
}  // namespace

void Multigrid::galerkin_symbolic(int l) {
  MultigridLevel& L = levels_[l];
  const SparseMatrixD& A = level_matrix(l);
  product_pattern(A, L.P, L.ap_outer, L.ap_inner);
  // pattern of R (A P): column j of R A P gathers the columns k of R over the rows k of (A P)(:, j)
  const int nc = static_cast<int>(L.P.cols());
  std::vector<int> outer(nc + 1, 0), inner;
  std::vector<int> stamp(nc, -1);
  std::vector<char> dead(nc, 0);
  for (int d : L.dead) dead[d] = 1;
  for (int j = 0; j < nc; ++j) {
    const std::size_t begin = inner.size();
    for (int p = L.ap_outer[j]; p < L.ap_outer[j + 1]; ++p)
      for (SparseMatrixD::InnerIterator r(L.R, L.ap_inner[p]); r; ++r) {
        const int i = static_cast<int>(r.row());
        if (stamp[i] != j) stamp[i] = j, inner.push_back(i);
      }
    if (dead[j] && stamp[j] != j) stamp[j] = j, inner.push_back(j);
    std::sort(inner.begin() + static_cast<std::ptrdiff_t>(begin), inner.end());
    outer[j + 1] = static_cast<int>(inner.size());
  }
  std::vector<double> zeros(inner.size(), 0.0);
  SparseMatrixD& Ac = levels_[l + 1].A;
  Ac = Eigen::Map<const SparseMatrixD>(nc, nc, static_cast<Eigen::Index>(inner.size()), outer.data(),
                                       inner.data(), zeros.data());
  // A_c is symmetric: the numeric pass computes its upper triangle and mirrors the lower one
  L.mirror_to.clear();
  L.mirror_from.clear();
  for (int j = 0; j < nc; ++j)
    for (int c = Ac.outerIndexPtr()[j]; c < Ac.outerIndexPtr()[j + 1]; ++c) {
      const int i = Ac.innerIndexPtr()[c];
      if (i <= j) continue;
      const int* b = Ac.innerIndexPtr() + Ac.outerIndexPtr()[i];
      const int* e = Ac.innerIndexPtr() + Ac.outerIndexPtr()[i + 1];
      const int* m = std::lower_bound(b, e, j);  // the pattern is symmetric: (j, i) exists
      L.mirror_to.push_back(c);
      L.mirror_from.push_back(static_cast<int>(m - Ac.innerIndexPtr()));
    }
  L.dead_slots.clear();
  for (int d : L.dead) {
    const int* b = Ac.innerIndexPtr() + Ac.outerIndexPtr()[d];
    const int* e = Ac.innerIndexPtr() + Ac.outerIndexPtr()[d + 1];
    L.dead_slots.push_back(static_cast<int>(std::lower_bound(b, e, d) - Ac.innerIndexPtr()));
  }
  galerkin_numeric(l);
}

void Multigrid::galerkin_numeric(int l) {
  MultigridLevel& L = levels_[l];
  const SparseMatrixD& A = level_matrix(l);
  SparseMatrixD& Ac = levels_[l + 1].A;
  const int nc = static_cast<int>(Ac.cols());
  const int* a_outer = A.outerIndexPtr();
  const int* a_inner = A.innerIndexPtr();
  const double* a_val = A.valuePtr();
  const int* r_outer = L.R.outerIndexPtr();
  const int* r_inner = L.R.innerIndexPtr();
  const double* r_val = L.R.valuePtr();
  const int* c_outer = Ac.outerIndexPtr();
  const int* c_inner = Ac.innerIndexPtr();
  double* c_val = Ac.valuePtr();
  std::vector<double> w(A.rows(), 0.0), wc(nc, 0.0);
  for (int j = 0; j < nc; ++j) {
    // w = (A P)(:, j)
    for (SparseMatrixD::InnerIterator p(L.P, j); p; ++p) {
      const int col = static_cast<int>(p.row());
      const double pv = p.value();
      for (int q = a_outer[col]; q < a_outer[col + 1]; ++q) w[a_inner[q]] += a_val[q] * pv;
    }
    // wc = (R w)_i for i <= j (rows of R ascending), clearing w on the way
    for (int p = L.ap_outer[j]; p < L.ap_outer[j + 1]; ++p) {
      const int k = L.ap_inner[p];
      const double v = w[k];
      w[k] = 0.0;
      if (v == 0.0) continue;
      for (int q = r_outer[k]; q < r_outer[k + 1] && r_inner[q] <= j; ++q) wc[r_inner[q]] += r_val[q] * v;
    }
    for (int c = c_outer[j]; c < c_outer[j + 1] && c_inner[c] <= j; ++c) {
      c_val[c] = wc[c_inner[c]];
      wc[c_inner[c]] = 0.0;
    }
  }
  for (std::size_t m = 0; m < L.mirror_to.size(); ++m) c_val[L.mirror_to[m]] = c_val[L.mirror_from[m]];
  for (int s : L.dead_slots) c_val[s] += 1.0;  // the dead dofs' rows and columns vanish: identity
}

}  // namespace loom::physics
