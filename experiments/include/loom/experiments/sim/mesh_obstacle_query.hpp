#pragma once
// A triangle-mesh obstacle as a remesh::ObstacleQuery (sizing criterion 4): the nearest point on
// the obstacle's surface at its current pose, found through a bounding-volume hierarchy of its
// faces. CGAL-free header.
#include <Eigen/Core>
#include <optional>

#include "loom/core/mesh_arrays.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/remesh/obstacle_query.hpp"

namespace loom::experiments {

class MeshObstacleQuery : public remesh::ObstacleQuery {
 public:
  // x: n x 3 positions at the current time; faces: m x 3.
  MeshObstacleQuery(const core::MatX3& x, const core::MatX3i& faces);
  std::optional<Eigen::Vector3d> nearest_point(const Eigen::Vector3d& x, double max_distance) const override;

  struct Nearest {
    Eigen::Vector3d point;   // nearest surface point
    Eigen::Vector3d normal;  // unit normal of the face holding it (outward for outward meshes)
    int face = -1;
  };
  // The nearest surface point within max_distance with its face; ties keep the first face found.
  std::optional<Nearest> nearest(const Eigen::Vector3d& x, double max_distance) const;

 private:
  core::MatX3 x_;
  core::MatX3i faces_;
  std::vector<physics::collision::Aabb> boxes_;
  physics::collision::Bvh bvh_;
};

}  // namespace loom::experiments
