// Analytic obstacles for the proximity sizing criterion. CGAL-free.
#include "loom/remesh/obstacle_query.hpp"

#include <cmath>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::remesh {

PlaneObstacle::PlaneObstacle(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) : point_(point) {
  if (!(normal.norm() > 0)) throw Error("plane obstacle: normal must be non-zero");
  normal_ = normal.normalized();
}

std::optional<Eigen::Vector3d> PlaneObstacle::nearest_point(const Eigen::Vector3d& x, double max_distance) const {
  double d = normal_.dot(x - point_);
  if (std::abs(d) > max_distance) return std::nullopt;
  return Eigen::Vector3d(x - d * normal_);
}

SphereObstacle::SphereObstacle(const Eigen::Vector3d& centre, double radius) : centre_(centre), radius_(radius) {
  if (!(radius > 0)) throw Error("sphere obstacle: radius must be positive (got " + num(radius) + ")");
}

std::optional<Eigen::Vector3d> SphereObstacle::nearest_point(const Eigen::Vector3d& x, double max_distance) const {
  Eigen::Vector3d r = x - centre_;
  double len = r.norm();
  if (len == 0 || std::abs(len - radius_) > max_distance) return std::nullopt;
  return Eigen::Vector3d(centre_ + radius_ * r / len);
}

}  // namespace loom::remesh
