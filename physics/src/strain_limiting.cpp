// Strain limiting by the augmented-Lagrangian solver (METHOD.md §7, supplement §2).
#include "loom/physics/strain_limiting.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "loom/physics/energies/stretching.hpp"

// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's fixed-size JacobiSVD.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace loom::physics {

namespace principal_stretch {
void evaluate(const Eigen::Matrix<double, 9, 1>& x, const Eigen::Matrix2d& beta, Eigen::Vector2d& d,
              Eigen::Matrix<double, 9, 2>* grad) {
  const Eigen::Matrix<double, 3, 2> F = stretching::deformation_gradient(x, beta);
  Eigen::JacobiSVD<Eigen::Matrix<double, 3, 2>> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  d = svd.singularValues();
  if (!grad) return;
  // Δ β with Δ = [[-1,-1],[1,0],[0,1]] (METHOD.md §1)
  Eigen::Matrix<double, 3, 2> Db;
  Db.row(0) = -beta.row(0) - beta.row(1);
  Db.row(1) = beta.row(0);
  Db.row(2) = beta.row(1);
  const Eigen::Matrix3d U = svd.matrixU();
  const Eigen::Matrix2d V = svd.matrixV();
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)  // supplement eq. 27
      grad->block<3, 1>(3 * j, k) = Db.row(j).dot(V.col(k)) * U.col(k);
}
}  // namespace principal_stretch

namespace {
Eigen::Matrix2d beta_of(const State& s, int f) {
  Eigen::Matrix2d b;
  b << s.Dm_inv(f, 0), s.Dm_inv(f, 1), s.Dm_inv(f, 2), s.Dm_inv(f, 3);
  return b;
}
}  // namespace

StrainLimitProblem::StrainLimitProblem(const State& state, const MatX3& x_target, double sigma_min,
                                       double sigma_max)
    : state_(state), sigma_min_(sigma_min), sigma_max_(sigma_max) {
  const int n = state.num_vertices();
  target_.resize(3 * n);
  for (int i = 0; i < n; ++i) target_.segment<3>(3 * i) = x_target.row(i).transpose();
  const double mean_mass = n > 0 ? state.mass.sum() / n : 1.0;
  weight_.resize(n);
  for (int i = 0; i < n; ++i) weight_[i] = state.pinned[i] ? 0.0 : state.mass[i] / mean_mass;
}

double StrainLimitProblem::objective(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const {
  gradient.resize(x.size());
  double f = 0;
  for (int i = 0; i < state_.num_vertices(); ++i) {
    const Eigen::Vector3d dx = x.segment<3>(3 * i) - target_.segment<3>(3 * i);
    f += 0.5 * weight_[i] * dx.squaredNorm();  // METHOD.md §7, Σ (m_i/m̄)|x_i - x̃_i|²/2
    gradient.segment<3>(3 * i) = weight_[i] * dx;
  }
  return f;
}

void StrainLimitProblem::constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g,
                                     std::vector<SparseGradient>* gradients) const {
  const int m = state_.num_faces();
  g.resize(4 * m);
  if (gradients) gradients->resize(4 * m);
  Eigen::Matrix<double, 9, 1> xf;
  Eigen::Vector2d d;
  Eigen::Matrix<double, 9, 2> grad;
  for (int f = 0; f < m; ++f) {
    const int t[3] = {state_.faces(f, 0), state_.faces(f, 1), state_.faces(f, 2)};
    for (int a = 0; a < 3; ++a) xf.segment<3>(3 * a) = x.segment<3>(3 * t[a]);
    principal_stretch::evaluate(xf, beta_of(state_, f), d, gradients ? &grad : nullptr);
    const double w = std::sqrt(state_.rest_area[f]);  // METHOD.md §7, √A weighting
    for (int k = 0; k < 2; ++k) {
      g[4 * f + 2 * k] = w * (d[k] - sigma_max_);
      g[4 * f + 2 * k + 1] = w * (sigma_min_ - d[k]);
      if (!gradients) continue;
      SparseGradient& up = (*gradients)[4 * f + 2 * k];
      SparseGradient& lo = (*gradients)[4 * f + 2 * k + 1];
      up.clear(), lo.clear();
      for (int a = 0; a < 3; ++a) {
        if (state_.pinned[t[a]]) continue;  // fixed coordinates carry no gradient
        for (int c = 0; c < 3; ++c) {
          up.add(3 * t[a] + c, w * grad(3 * a + c, k));
          lo.add(3 * t[a] + c, -w * grad(3 * a + c, k));
        }
      }
    }
  }
}

ConstraintReport limit_strain(State& state, double dt, const ConstraintSolverParams& params) {
  const StrainLimits& lim = state.material.strain_limits;
  if (!lim.enabled) {
    ConstraintReport r;
    r.converged = true;
    return r;
  }
  const MatX3 x_target = state.x;
  StrainLimitProblem problem(state, x_target, lim.min, lim.max);
  Eigen::VectorXd x(3 * state.num_vertices());
  for (int i = 0; i < state.num_vertices(); ++i) x.segment<3>(3 * i) = state.x.row(i).transpose();
  ConstraintReport r = solve_augmented_lagrangian(problem, x, params);
  for (int i = 0; i < state.num_vertices(); ++i) {
    const Eigen::Vector3d xi = x.segment<3>(3 * i);
    state.v.row(i) += (xi - x_target.row(i).transpose()).transpose() / dt;  // METHOD.md §4, v += Δx/dt
    state.x.row(i) = xi.transpose();
  }
  return r;
}

Eigen::Vector2d principal_stretch_range(const State& s) {
  double lo = INFINITY, hi = -INFINITY;
  Eigen::Matrix<double, 9, 1> xf;
  Eigen::Vector2d d;
  for (int f = 0; f < s.num_faces(); ++f) {
    for (int a = 0; a < 3; ++a) xf.segment<3>(3 * a) = s.x.row(s.faces(f, a)).transpose();
    principal_stretch::evaluate(xf, beta_of(s, f), d, nullptr);
    lo = std::min(lo, d[1]);
    hi = std::max(hi, d[0]);
  }
  return {lo, hi};
}

std::vector<double> largest_principal_stretches(const State& s) {
  std::vector<double> out(s.num_faces());
  Eigen::Matrix<double, 9, 1> xf;
  Eigen::Vector2d d;
  for (int f = 0; f < s.num_faces(); ++f) {
    for (int a = 0; a < 3; ++a) xf.segment<3>(3 * a) = s.x.row(s.faces(f, a)).transpose();
    principal_stretch::evaluate(xf, beta_of(s, f), d, nullptr);
    out[f] = d[0];
  }
  return out;
}

}  // namespace loom::physics
