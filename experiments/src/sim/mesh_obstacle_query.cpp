#include "loom/experiments/sim/mesh_obstacle_query.hpp"

#include <Eigen/Geometry>
#include <limits>

#include "loom/physics/collision/proximity.hpp"

namespace loom::experiments {

namespace col = physics::collision;

MeshObstacleQuery::MeshObstacleQuery(const core::MatX3& x, const core::MatX3i& faces) : x_(x), faces_(faces) {
  boxes_.resize(faces.rows());
  for (int f = 0; f < faces.rows(); ++f) {
    col::Aabb b;
    b.lo = b.hi = x.row(faces(f, 0)).transpose();
    for (int k = 1; k < 3; ++k) {
      b.lo = b.lo.cwiseMin(x.row(faces(f, k)).transpose());
      b.hi = b.hi.cwiseMax(x.row(faces(f, k)).transpose());
    }
    boxes_[f] = b;
  }
  bvh_.build(boxes_);
}

std::optional<MeshObstacleQuery::Nearest> MeshObstacleQuery::nearest(const Eigen::Vector3d& p, double max_distance) const {
  col::Aabb q;
  q.lo = p.array() - max_distance;
  q.hi = p.array() + max_distance;
  col::Bvh probe;
  probe.build({q});
  double best = std::numeric_limits<double>::infinity();
  Nearest out;
  // Faces in tree order; ties keep the first found, so the answer is reproducible.
  probe.overlaps(bvh_, [&](int, int f) {
    const Eigen::Vector3d a = x_.row(faces_(f, 0)).transpose(), b = x_.row(faces_(f, 1)).transpose(),
                          c0 = x_.row(faces_(f, 2)).transpose();
    const Eigen::Vector3d w = col::closest_point_triangle(p, a, b, c0);  // barycentric weights
    const Eigen::Vector3d c = w[0] * a + w[1] * b + w[2] * c0;
    double d = (c - p).norm();
    if (d < best) {
      best = d;
      out.point = c;
      out.normal = (b - a).cross(c0 - a).normalized();
      out.face = f;
    }
  });
  if (best <= max_distance) return out;
  return std::nullopt;
}

std::optional<Eigen::Vector3d> MeshObstacleQuery::nearest_point(const Eigen::Vector3d& p, double max_distance) const {
  if (auto n = nearest(p, max_distance)) return n->point;
  return std::nullopt;
}

}  // namespace loom::experiments
