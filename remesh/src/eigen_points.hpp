#pragma once
// Eigen copies of the mesh's CGAL points and vectors, for the remesher's floating-point geometry
// (the exact predicates keep working on the CGAL types). Private to remesh/src.
#include <Eigen/Core>

#include "loom/core/cloth_mesh.hpp"

namespace loom::remesh {

inline Eigen::Vector2d ev(const core::Point2& p) { return {p.x(), p.y()}; }
inline Eigen::Vector3d ev(const core::Point3& p) { return {p.x(), p.y(), p.z()}; }
inline Eigen::Vector3d ev(const core::Vector3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace loom::remesh
