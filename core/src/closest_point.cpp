// Closest point of a triangle to a point (see closest_point.hpp).
#include "loom/core/closest_point.hpp"

#include <algorithm>

namespace loom::core {

using Eigen::Vector3d;

Vector3d closest_point_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  // Voronoi regions of the vertices, edges and interior (Ericson, Real-Time Collision Detection §5.1.5).
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 - d3 > 0 ? d1 / (d1 - d3) : 0;
    return {1 - v, v, 0};
  }
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 - d6 > 0 ? d2 / (d2 - d6) : 0;
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) + (d5 - d6) > 0 ? (d4 - d3) / ((d4 - d3) + (d5 - d6)) : 0;
    return {0, 1 - w, w};
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate (zero-area) triangle: best of the three edges
    Vector3d best(1, 0, 0);
    double best_d = (p - a).squaredNorm();
    const Vector3d* corners[3] = {&a, &b, &c};
    for (int k = 0; k < 3; ++k) {
      const Vector3d& e0 = *corners[k];
      const Vector3d& e1 = *corners[(k + 1) % 3];
      const double len2 = (e1 - e0).squaredNorm();
      const double s = len2 > 0 ? std::clamp((p - e0).dot(e1 - e0) / len2, 0.0, 1.0) : 0.0;
      const double d = (p - (e0 + s * (e1 - e0))).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best.setZero();
        best[k] = 1 - s, best[(k + 1) % 3] = s;
      }
    }
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return {1 - v - w, v, w};
}

}  // namespace loom::core
