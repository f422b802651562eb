#pragma once
// External forces (METHOD.md §4): gravity, wind / air drag on faces, handle springs.
#include <Eigen/Core>

namespace loom::physics {

// Air moving at `velocity`; the force on a face of area A, unit normal n, mean velocity v_f is
// ρ A |v_n| v_n n + drag A v_t, with v_rel = velocity - v_f, v_n = n·v_rel, v_t = v_rel - v_n n.
struct Wind {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  double density = 0.0;                                 // ρ, kg/m^3
  double drag = 0.0;                                    // kg/(m^2 s)
};

namespace wind {
// Total force on a face of material area A with world corners p0, p1, p2 (which give n) and
// mean velocity v_face; each vertex receives a third. Treated explicitly in the implicit step.
Eigen::Vector3d face_force(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const Eigen::Vector3d& p2, double area, const Eigen::Vector3d& v_face,
                           const Wind& w);
}  // namespace wind

namespace handle_spring {
// W = k |x - target|² / 2 for a vertex pulled to a scripted target (soft handle).
inline double energy(const Eigen::Vector3d& x, const Eigen::Vector3d& target, double k) {
  return 0.5 * k * (x - target).squaredNorm();
}
inline Eigen::Vector3d gradient(const Eigen::Vector3d& x, const Eigen::Vector3d& target, double k) {
  return k * (x - target);
}
}  // namespace handle_spring

}  // namespace loom::physics
