// Smoothed-aggregation multigrid, setup half: parameter checks, greedy aggregation of the block
// graph, near-nullspace, tentative and smoothed prolongators (physics/multigrid.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/physics/multigrid.hpp"

namespace loom::physics {

namespace {
// A tentative column whose norm after orthogonalisation against the previous ones falls below
// this fraction of its original norm is numerically dependent (e.g. the rotation about the line
// through a two-vertex aggregate) and is dropped: a "dead" coarse dof.
constexpr double kRankTolerance = 1e-8;

// Frobenius norm of each diagonal block and of every off-diagonal block (i, j), row-compressed by i.
struct BlockGraph {
  std::vector<double> diag;     // |A_ii|_F
  std::vector<int> offsets;     // n + 1
  std::vector<int> neighbours;  // ascending within a node
  std::vector<double> norms;    // |A_ij|_F
};

BlockGraph block_graph(const SparseMatrixD& A, int block) {
  const int n = static_cast<int>(A.cols()) / block;
  BlockGraph g;
  g.diag.assign(n, 0.0);
  g.offsets.assign(n + 1, 0);
  std::vector<double> acc(n, 0.0);
  std::vector<int> stamp(n, -1), touched;
  for (int i = 0; i < n; ++i) {
    touched.clear();
    for (int c = 0; c < block; ++c)
      for (SparseMatrixD::InnerIterator it(A, i * block + c); it; ++it) {
        const int j = static_cast<int>(it.row()) / block;
        if (stamp[j] != i) stamp[j] = i, acc[j] = 0.0, touched.push_back(j);
        acc[j] += it.value() * it.value();
      }
    std::sort(touched.begin(), touched.end());
    for (int j : touched) {
      if (j == i) {
        g.diag[i] = std::sqrt(acc[j]);
      } else {
        g.neighbours.push_back(j);
        g.norms.push_back(std::sqrt(acc[j]));
      }
    }
    g.offsets[i + 1] = static_cast<int>(g.neighbours.size());
  }
  return g;
}

// Near-nullspace of the fine level: translations e_c and, optionally, rotations e_a × (x - c) / L
// about the centroid c, scaled by the largest distance L from it.
Eigen::MatrixXd fine_nullspace(const MatX3& x, int n, bool rotations) {
  const bool rot = rotations && x.rows() == n && n > 0;
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(n), rot ? 6 : 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) B(3 * i + c, c) = 1.0;
  if (!rot) return B;
  const Eigen::RowVector3d centre = x.colwise().mean();
  double L = 0;
  for (int i = 0; i < n; ++i) L = std::max(L, (x.row(i) - centre).norm());
  if (!(L > 0)) L = 1.0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = (x.row(i) - centre).transpose() / L;
    for (int a = 0; a < 3; ++a) B.block<3, 1>(3 * i, 3 + a) = Eigen::Vector3d::Unit(a).cross(d);
  }
  return B;
}

// Block-diagonal sparse matrix of the diagonal blocks of A, or of their inverses.
SparseMatrixD block_diagonal(const SparseMatrixD& A, int block, const std::vector<double>* inverse) {
  const int n = static_cast<int>(A.cols()) / block;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(n) * block * block);
  for (int i = 0; i < n; ++i) {
    if (inverse) {
      const double* D = inverse->data() + static_cast<std::size_t>(i) * block * block;
      for (int c = 0; c < block; ++c)
        for (int r = 0; r < block; ++r) t.emplace_back(i * block + r, i * block + c, D[c * block + r]);
    } else {
      for (int c = 0; c < block; ++c)
        for (SparseMatrixD::InnerIterator it(A, i * block + c); it; ++it)
          if (it.row() / block == i) t.emplace_back(static_cast<int>(it.row()), i * block + c, it.value());
    }
  }
  SparseMatrixD D(A.rows(), A.cols());
  D.setFromTriplets(t.begin(), t.end());
  return D;
}
}  // namespace

void validate(const MultigridParams& p) {
  auto fail = [](const char* key, const std::string& what) {
    throw ConfigError(std::string("multigrid.") + key, what);
  };
  if (p.coarse_size < 1) fail("coarse_size", "must be at least 1, got " + std::to_string(p.coarse_size));
  if (p.max_levels < 1) fail("max_levels", "must be at least 1, got " + std::to_string(p.max_levels));
  if (!(p.strength_threshold >= 0 && p.strength_threshold <= 1))
    fail("strength_threshold", "must be in [0, 1], got " + num(p.strength_threshold));
  if (p.smoother_sweeps < 1) fail("smoother_sweeps", "must be at least 1, got " + std::to_string(p.smoother_sweeps));
  if (!(p.prolongator_damping > 0 && p.prolongator_damping <= 2))
    fail("prolongator_damping", "must be in (0, 2], got " + num(p.prolongator_damping));
  if (p.spectral_radius_iterations < 1)
    fail("spectral_radius_iterations", "must be at least 1, got " + std::to_string(p.spectral_radius_iterations));
}

std::vector<int> aggregate_nodes(const SparseMatrixD& A, int block, double theta, int& num_aggregates) {
  const BlockGraph g = block_graph(A, block);
  const int n = static_cast<int>(g.diag.size());
  // strong neighbours, ascending
  std::vector<int> s_off(n + 1, 0), strong;
  strong.reserve(g.neighbours.size());
  for (int i = 0; i < n; ++i) {
    for (int p = g.offsets[i]; p < g.offsets[i + 1]; ++p) {
      const int j = g.neighbours[p];
      if (g.norms[p] > theta * std::sqrt(g.diag[i] * g.diag[j])) strong.push_back(j);
    }
    s_off[i + 1] = static_cast<int>(strong.size());
  }
  std::vector<int> agg(n, -1);
  int na = 0;
  // (1) roots whose strong neighbourhood is entirely free
  for (int i = 0; i < n; ++i) {
    if (agg[i] != -1 || s_off[i] == s_off[i + 1]) continue;
    bool free = true;
    for (int p = s_off[i]; p < s_off[i + 1] && free; ++p) free = agg[strong[p]] == -1;
    if (!free) continue;
    agg[i] = na;
    for (int p = s_off[i]; p < s_off[i + 1]; ++p) agg[strong[p]] = na;
    ++na;
  }
  // (2) join a neighbouring aggregate of step 1
  const std::vector<int> first = agg;
  for (int i = 0; i < n; ++i) {
    if (agg[i] != -1) continue;
    for (int p = s_off[i]; p < s_off[i + 1]; ++p)
      if (first[strong[p]] != -1) {
        agg[i] = first[strong[p]];
        break;
      }
  }
  // (3) the rest, with their free strong neighbours (isolated nodes alone)
  for (int i = 0; i < n; ++i) {
    if (agg[i] != -1) continue;
    agg[i] = na;
    for (int p = s_off[i]; p < s_off[i + 1]; ++p)
      if (agg[strong[p]] == -1) agg[strong[p]] = na;
    ++na;
  }
  num_aggregates = na;
  return agg;
}

Multigrid::Multigrid(MultigridParams params) : params_(params) { validate(params_); }

void Multigrid::setup(const SparseMatrixD& A, const MatX3& positions) {
  if (A.rows() != A.cols() || A.rows() % 3 != 0)
    throw SolverError("multigrid: the system matrix must be square with 3 unknowns per vertex, got " +
                      std::to_string(A.rows()) + " x " + std::to_string(A.cols()));
  fine_ = &A;
  analysed_ = false;
  levels_.clear();
  levels_.emplace_back();
  levels_[0].block = 3;
  levels_[0].nullspace = fine_nullspace(positions, static_cast<int>(A.rows() / 3), params_.rotations);
  for (int l = 0;; ++l) {
    const SparseMatrixD& Al = level_matrix(l);
    if (Al.rows() <= params_.coarse_size || num_levels() >= params_.max_levels) break;
    const int b = levels_[l].block;
    const int k = static_cast<int>(levels_[l].nullspace.cols());
    int na = 0;
    std::vector<int> agg = aggregate_nodes(Al, b, params_.strength_threshold, na);
    if (static_cast<Eigen::Index>(na) * k >= Al.rows()) break;  // no coarsening possible

    // tentative prolongator: the near-nullspace on each aggregate, orthonormalised (modified
    // Gram-Schmidt, twice); the coefficients R are the coarse near-nullspace
    const int n = static_cast<int>(Al.rows()) / b;
    std::vector<int> start(na + 1, 0), members(n);
    for (int i = 0; i < n; ++i) ++start[agg[i] + 1];
    for (int a = 0; a < na; ++a) start[a + 1] += start[a];
    {
      std::vector<int> fill(start.begin(), start.end() - 1);
      for (int i = 0; i < n; ++i) members[fill[agg[i]]++] = i;  // ascending within an aggregate
    }
    const Eigen::MatrixXd& B = levels_[l].nullspace;
    Eigen::MatrixXd Bc = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(na) * k, k);
    std::vector<Eigen::Triplet<double>> t;
    std::vector<int> dead;
    for (int a = 0; a < na; ++a) {
      const int m = start[a + 1] - start[a];
      Eigen::MatrixXd Q(m * b, k);
      for (int q = 0; q < m; ++q) Q.middleRows(q * b, b) = B.middleRows(members[start[a] + q] * b, b);
      Eigen::MatrixXd Rl = Eigen::MatrixXd::Zero(k, k);
      for (int j = 0; j < k; ++j) {
        const double norm0 = Q.col(j).norm();
        for (int pass = 0; pass < 2; ++pass)
          for (int i = 0; i < j; ++i) {
            const double c = Q.col(i).dot(Q.col(j));
            Rl(i, j) += c;
            Q.col(j) -= c * Q.col(i);
          }
        const double nq = Q.col(j).norm();
        if (!(nq > kRankTolerance * norm0)) {
          Q.col(j).setZero();
          dead.push_back(a * k + j);
        } else {
          Q.col(j) /= nq;
          Rl(j, j) = nq;
        }
      }
      Bc.middleRows(a * k, k) = Rl;
      for (int q = 0; q < m; ++q)
        for (int r = 0; r < b; ++r)
          for (int j = 0; j < k; ++j)
            if (Q(q * b + r, j) != 0.0) t.emplace_back(members[start[a] + q] * b + r, a * k + j, Q(q * b + r, j));
    }
    MultigridLevel& L = levels_[l];
    L.aggregates = std::move(agg);
    L.dead = std::move(dead);
    L.P_tent.resize(Al.rows(), static_cast<Eigen::Index>(na) * k);
    L.P_tent.setFromTriplets(t.begin(), t.end());

    // smoothed prolongator P = (I - ω D⁻¹A) P_tent, ω = damping / ρ(D⁻¹A)
    build_smoother(l);
    const SparseMatrixD Dinv = block_diagonal(Al, b, &L.diag_inverse);
    const SparseMatrixD D = block_diagonal(Al, b, nullptr);
    Eigen::VectorXd x(Al.rows());
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = 1.0 + std::sin(1.0 + static_cast<double>(i));  // fixed start
    for (int it = 0; it < params_.spectral_radius_iterations; ++it) {
      x = Dinv * (Al * x);
      x /= x.norm();
    }
    L.spectral_radius = x.dot(Al * x) / x.dot(D * x);  // Rayleigh quotient of D⁻¹A in the D inner product
    const double omega = params_.prolongator_damping / L.spectral_radius;
    const SparseMatrixD AP = Al * L.P_tent;
    L.P = L.P_tent - omega * SparseMatrixD(Dinv * AP);
    L.P.makeCompressed();
    L.R = L.P.transpose();

    MultigridLevel next;
    next.block = k;
    next.nullspace = std::move(Bc);
    levels_.push_back(std::move(next));
    galerkin_symbolic(l);
  }
  finish();
}

}  // namespace loom::physics
