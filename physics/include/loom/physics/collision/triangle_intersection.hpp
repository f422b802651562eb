#pragma once
// Exact triangle-triangle intersection of closed triangles (touching counts), built only on the
// exact orientation predicates, and the count of intersecting face pairs (penetrations, issue 5
// telemetry) between two meshes or within one, through the BVH. CGAL-free.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "loom/physics/collision/bvh.hpp"

namespace loom::physics::collision {

// Closed segment [a, b] against closed triangle (p, q, r); degenerate triangles are their edges.
bool segment_intersects_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p,
                                 const Eigen::Vector3d& q, const Eigen::Vector3d& r);
// Closed segments in space.
bool segments_intersect(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& d);
// Closed triangles: true when they share at least one point (including touching and coplanar
// overlap). Two triangles meet iff an edge of one meets the other.
bool triangles_intersect(const std::array<Eigen::Vector3d, 3>& s, const std::array<Eigen::Vector3d, 3>& t);

// Face pairs (face of a, face of b) whose triangles at positions xa, xb intersect, sorted.
// Updates the meshes' boxes to the static positions.
std::vector<std::array<int, 2>> intersecting_face_pairs(SweptMesh& a, const Eigen::MatrixXd& xa, SweptMesh& b,
                                                        const Eigen::MatrixXd& xb);
// Within one mesh: pairs f < g not sharing a vertex whose triangles intersect, sorted.
std::vector<std::array<int, 2>> self_intersecting_face_pairs(SweptMesh& mesh, const Eigen::MatrixXd& x);

}  // namespace loom::physics::collision
