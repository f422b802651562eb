#include "world_gap.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

namespace loom::remesh {

namespace {
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

double star_replacement_gap(const StarPoint& old_centre, const StarPoint& new_centre,
                            const std::vector<StarPoint>& link, const std::vector<StarTriangle>& next) {
  const Eigen::Vector2d u0 = old_centre.u, u1 = new_centre.u;
  // At u0: the new map there, from the new triangle holding u0 (the most inside one).
  double best_inside = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d at_u0 = new_centre.x;
  for (const StarTriangle& t : next) {
    const Eigen::Vector2d a = t.p[0].u, e1 = t.p[1].u - a, e2 = t.p[2].u - a;
    const double area = cross(e1, e2);
    if (!(area != 0)) continue;
    const double b1 = cross(u0 - a, e2) / area, b2 = cross(e1, u0 - a) / area;
    const double inside = std::min({1 - b1 - b2, b1, b2});
    if (inside > best_inside) {
      best_inside = inside;
      at_u0 = t.p[0].x + b1 * (t.p[1].x - t.p[0].x) + b2 * (t.p[2].x - t.p[0].x);
    }
  }
  double worst = (old_centre.x - at_u0).norm();
  // Old spoke u0 + t (u_w - u0) against new spoke u1 + s (u_w' - u1), 0 < t, s < 1.
  const Eigen::Vector2d r = u1 - u0;
  for (std::size_t i = 0; i < link.size(); ++i) {
    const Eigen::Vector2d a = link[i].u - u0;
    const Eigen::Vector3d xa = link[i].x - old_centre.x;
    for (std::size_t j = 0; j < link.size(); ++j) {
      if (j == i) continue;
      const Eigen::Vector2d b = link[j].u - u1;
      const double det = cross(a, b);
      if (det == 0) continue;
      const double t = cross(r, b) / det, s = cross(r, a) / det;
      if (!(t > 0 && t < 1 && s > 0 && s < 1)) continue;
      worst = std::max(worst, ((old_centre.x + t * xa) - (new_centre.x + s * (link[j].x - new_centre.x))).norm());
    }
  }
  return worst;
}

std::pair<double, double> principal_stretches(const StarPoint (&p)[3]) {
  Eigen::Matrix2d Du;
  Du << p[1].u - p[0].u, p[2].u - p[0].u;
  const double det = Du.determinant();
  if (!(det != 0)) return {std::nan(""), std::nan("")};
  Eigen::Matrix<double, 3, 2> Dx;
  Dx << p[1].x - p[0].x, p[2].x - p[0].x;
  const Eigen::Matrix<double, 3, 2> F = Dx * Du.inverse();
  // Eigenvalues of the 2x2 C = F^T F in closed form.
  const Eigen::Matrix2d C = F.transpose() * F;
  const double half_tr = 0.5 * (C(0, 0) + C(1, 1)), dc = C.determinant();
  const double disc = std::sqrt(std::max(0.0, half_tr * half_tr - dc));
  return {std::sqrt(std::max(0.0, half_tr - disc)), std::sqrt(std::max(0.0, half_tr + disc))};
}

}  // namespace loom::remesh
