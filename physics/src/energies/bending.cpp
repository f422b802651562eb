// Dihedral-angle bending kernel (METHOD.md §4, bending), gradients after Bridson et al. 2003.
#include "loom/physics/energies/bending.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace loom::physics::bending {

double dihedral_angle(const Vec12& x) {
  Eigen::Vector3d p0 = x.segment<3>(0), p1 = x.segment<3>(3), pa = x.segment<3>(6), pb = x.segment<3>(9);
  Eigen::Vector3d e = p1 - p0;
  Eigen::Vector3d nA = e.cross(pa - p0), nB = (pb - p0).cross(e);
  double s = nA.cross(nB).dot(e.normalized());
  double c = nA.dot(nB);
  return std::atan2(s, c);
}

Vec12 angle_gradient(const Vec12& x) {
  Eigen::Vector3d p0 = x.segment<3>(0), p1 = x.segment<3>(3), pa = x.segment<3>(6), pb = x.segment<3>(9);
  Eigen::Vector3d e = p1 - p0;
  double len = e.norm();
  // N1 = (pa-p0) x (pa-p1), N2 = (pb-p1) x (pb-p0): the unnormalised face normals
  Eigen::Vector3d nA = e.cross(pa - p0), nB = (pb - p0).cross(e);
  Eigen::Vector3d qA = nA / nA.squaredNorm(), qB = nB / nB.squaredNorm();
  // Bridson et al. 2003: u_a = |e| N1/|N1|², u_b = |e| N2/|N2|²,
  // u_0 = ((pa-p1)·e/|e|) N1/|N1|² + ((pb-p1)·e/|e|) N2/|N2|², u_1 = -((pa-p0)·e ...) ...
  // (the sign orients θ as dihedral_angle does)
  Vec12 g;
  g.segment<3>(6) = -len * qA;
  g.segment<3>(9) = -len * qB;
  g.segment<3>(0) = -((pa - p1).dot(e) / len) * qA - ((pb - p1).dot(e) / len) * qB;
  g.segment<3>(3) = ((pa - p0).dot(e) / len) * qA + ((pb - p0).dot(e) / len) * qB;
  return g;
}

double energy(const Vec12& x, double rest_angle, double weight, double k_bending) {
  double d = dihedral_angle(x) - rest_angle;
  return 0.25 * k_bending * weight * d * d;  // METHOD.md §4, W = k_b |e|²/(2(A1+A2)) (θ-θ̄)²/4
}

Vec12 gradient(const Vec12& x, double rest_angle, double weight, double k_bending) {
  double d = dihedral_angle(x) - rest_angle;
  return 0.5 * k_bending * weight * d * angle_gradient(x);
}

Mat12 hessian(const Vec12& x, double rest_angle, double weight, double k_bending) {
  Vec12 g = angle_gradient(x);
  return 0.5 * k_bending * weight * g * g.transpose();
}

}  // namespace loom::physics::bending
