#pragma once
// Exact orientation predicates on double coordinates: a floating-point filter with a certified
// error bound (Shewchuk 1997, static bounds) and an exact GMP rational fallback. CGAL-free.
#include <Eigen/Core>

namespace loom::physics::collision {

// Sign (+1, 0, -1) of det[b - a, c - a, d - a]: positive when d lies on the side of the plane
// (a, b, c) that (b - a) x (c - a) points to, 0 when the four points are coplanar.
int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d);
// Sign of det[b - a, c - a] in the plane.
int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace loom::physics::collision
