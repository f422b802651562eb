#pragma once
// Closest point of a triangle to a point in 3-D (Ericson, Real-Time Collision Detection
// §5.1.5), for collision proximity (physics) and the remesher's world-deviation bound on vertex
// relocation. CGAL-free.
#include <Eigen/Core>

namespace loom::core {

// Closest point of triangle (a, b, c) to p, as barycentric weights of a, b, c (>= 0, sum 1);
// a zero-area triangle gives the closest point of its three edges.
Eigen::Vector3d closest_point_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace loom::core
