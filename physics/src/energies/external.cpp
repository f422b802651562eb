// Wind and air drag on faces (METHOD.md §4).
#include "loom/physics/energies/external.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace loom::physics::wind {

Eigen::Vector3d face_force(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const Eigen::Vector3d& p2, double area, const Eigen::Vector3d& v_face,
                           const Wind& w) {
  Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
  double len = n.norm();
  if (!(len > 0)) return Eigen::Vector3d::Zero();
  n /= len;
  Eigen::Vector3d v_rel = w.velocity - v_face;
  double vn = n.dot(v_rel);
  Eigen::Vector3d vt = v_rel - vn * n;
  return w.density * area * std::abs(vn) * vn * n + w.drag * area * vt;  // METHOD.md §4, wind
}

}  // namespace loom::physics::wind
