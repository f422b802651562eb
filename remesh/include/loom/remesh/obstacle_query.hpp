#pragma once
// What the sizing field needs to know about obstacles (METHOD.md §2, criterion 4): the nearest
// obstacle point to a world position. CGAL-free, so tests supply analytic shapes and the
// simulation can supply its real obstacles later.
#include <Eigen/Core>
#include <optional>

namespace loom::remesh {

class ObstacleQuery {
 public:
  virtual ~ObstacleQuery() = default;
  // The nearest obstacle point to x (m) when it lies within max_distance (m), else nothing.
  virtual std::optional<Eigen::Vector3d> nearest_point(const Eigen::Vector3d& x, double max_distance) const = 0;
};

// The plane through `point` with unit `normal` (an analytic obstacle for tests and experiments).
class PlaneObstacle : public ObstacleQuery {
 public:
  PlaneObstacle(const Eigen::Vector3d& point, const Eigen::Vector3d& normal);
  std::optional<Eigen::Vector3d> nearest_point(const Eigen::Vector3d& x, double max_distance) const override;

 private:
  Eigen::Vector3d point_, normal_;
};

// A solid sphere: the nearest point on its surface (from outside).
class SphereObstacle : public ObstacleQuery {
 public:
  SphereObstacle(const Eigen::Vector3d& centre, double radius);
  std::optional<Eigen::Vector3d> nearest_point(const Eigen::Vector3d& x, double max_distance) const override;

 private:
  Eigen::Vector3d centre_;
  double radius_;
};

}  // namespace loom::remesh
