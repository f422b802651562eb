// Material point location on a uniform grid (material_grid.hpp).
#include "loom/core/material_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace loom::core {

MaterialGrid::MaterialGrid(const MatX2& u, const MatX3i& faces) : u_(u), faces_(faces) {
  const int m = static_cast<int>(faces.rows());
  if (m == 0 || u.rows() == 0) return;
  lo_ = u.colwise().minCoeff().transpose();
  const Eigen::Vector2d hi = u.colwise().maxCoeff().transpose();
  // About one face per cell: sqrt(m) cells along each side.
  const int side = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(m))));
  dims_ = {side, side};
  for (int k = 0; k < 2; ++k) cell_[k] = hi[k] > lo_[k] ? (hi[k] - lo_[k]) / side : 1.0;
  cells_.assign(static_cast<std::size_t>(side) * side, {});
  for (int f = 0; f < m; ++f) {
    Eigen::Vector2d a = corner(f, 0), b = a;
    for (int k = 1; k < 3; ++k) a = a.cwiseMin(corner(f, k)), b = b.cwiseMax(corner(f, k));
    const auto c0 = cell_of(a), c1 = cell_of(b);
    for (int i = c0[0]; i <= c1[0]; ++i)
      for (int j = c0[1]; j <= c1[1]; ++j) cells_[static_cast<std::size_t>(i) * dims_[1] + j].push_back(f);
  }
}

std::array<int, 2> MaterialGrid::cell_of(const Eigen::Vector2d& p) const {
  std::array<int, 2> c;
  for (int k = 0; k < 2; ++k)
    c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_[k])), 0, dims_[k] - 1);
  return c;
}

const std::vector<int>& MaterialGrid::candidates(const Eigen::Vector2d& p) const {
  static const std::vector<int> none;
  if (cells_.empty()) return none;
  const auto c = cell_of(p);
  return cells_[static_cast<std::size_t>(c[0]) * dims_[1] + c[1]];
}

bool MaterialGrid::barycentric(int f, const Eigen::Vector2d& p, Eigen::Vector3d& w) const {
  const Eigen::Vector2d a = corner(f, 0), e0 = corner(f, 1) - a, e1 = corner(f, 2) - a, d = p - a;
  const double det = e0.x() * e1.y() - e0.y() * e1.x();
  if (det == 0) return false;
  const double w1 = (d.x() * e1.y() - d.y() * e1.x()) / det, w2 = (e0.x() * d.y() - e0.y() * d.x()) / det;
  w = Eigen::Vector3d(1 - w1 - w2, w1, w2);
  return true;
}

int MaterialGrid::best_in_cell(const Eigen::Vector2d& p, Eigen::Vector3d& w) const {
  int best = -1;
  for (int f : candidates(p)) {
    Eigen::Vector3d wf;
    if (!barycentric(f, p, wf)) continue;
    if (best < 0 || wf.minCoeff() > w.minCoeff()) best = f, w = wf;
  }
  return best;
}

Eigen::Vector3d MaterialGrid::closest(int f, const Eigen::Vector2d& p, double& dist2) const {
  Eigen::Vector3d inside;
  if (barycentric(f, p, inside) && inside.minCoeff() >= 0) {
    dist2 = 0;
    return inside;
  }
  dist2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best(1, 0, 0);
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Eigen::Vector2d a = corner(f, i), d = corner(f, j) - a;
    const double len2 = d.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double d2 = (a + s * d - p).squaredNorm();
    if (d2 < dist2) {
      dist2 = d2;
      best.setZero();
      best(i) = 1 - s;
      best(j) = s;
    }
  }
  return best;
}

}  // namespace loom::core
