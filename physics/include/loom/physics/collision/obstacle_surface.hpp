#pragma once
// The outside of a rigid obstacle (METHOD.md §5). Obstacles are one-sided: their triangles are
// consistently oriented and their normals point to where the cloth belongs (closed meshes face
// outward; an open mesh such as a ground plane faces the cloth's side). Contact with an obstacle
// therefore never has to guess a side from the motion of the step: the outward normal of the
// obstacle feature in contact says which way the cloth must go. This type holds the obstacle's
// topology (built once) and its outward unit normals at given positions:
//   face    (b - a) x (c - a), normalised;
//   vertex  the angle-weighted mean of its faces' normals;
//   edge    the mean of its one or two faces' normals.
// CGAL-free.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "loom/core/mesh_arrays.hpp"

namespace loom::physics::collision {

class ObstacleSurface {
 public:
  ObstacleSurface() = default;
  // Topology of the triangles (m x 3, indices into `vertex_count` vertices). Throws loom::Error
  // naming the face when an index is out of range or a face repeats a vertex.
  ObstacleSurface(const core::MatX3i& faces, int vertex_count);
  // Recomputes every normal at positions x (vertex_count x 3). Throws loom::Error naming the
  // vertex when a position is not finite.
  void update(const core::MatX3& x);

  int vertex_count() const { return vertex_count_; }
  const core::MatX3i& faces() const { return faces_; }
  const Eigen::Vector3d& face_normal(int f) const { return face_normals_[f]; }
  const Eigen::Vector3d& vertex_normal(int v) const { return vertex_normals_[v]; }
  // Normal of the edge between vertices a and b (either order); zero when no face has that edge.
  Eigen::Vector3d edge_normal(int a, int b) const;

 private:
  core::MatX3i faces_;
  int vertex_count_ = 0;
  // Edges as sorted vertex pairs with their (one or two) faces, sorted for binary search.
  std::vector<std::pair<std::array<int, 2>, std::array<int, 2>>> edges_;
  std::vector<Eigen::Vector3d> face_normals_, vertex_normals_;
};

// Checks that an obstacle is usable as one-sided (see above): no edge is used twice in the same
// direction (consistent orientation) and no edge has more than two faces; a closed obstacle
// (every edge with two faces) must enclose a positive volume, i.e. face outward. Returns an
// empty string when it is, else what is wrong and where (edge or volume).
std::string obstacle_orientation_problem(const core::MatX3& x, const core::MatX3i& faces);

}  // namespace loom::physics::collision
