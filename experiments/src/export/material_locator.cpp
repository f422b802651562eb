// Material point location for frame-averaged velocities.
#include "loom/experiments/export/material_locator.hpp"

#include <cmath>
#include <limits>

#include "loom/core/errors.hpp"

namespace loom::experiments::vtk {

MaterialLocator::MaterialLocator(const FrameMesh& mesh) : mesh_(mesh), grid_(mesh.u, mesh.faces) {
  if (grid_.empty()) throw Error("material locator: a frame without triangles");
}

Eigen::Vector3d MaterialLocator::interpolate(int f, const Eigen::Vector3d& b) const {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) x += b(k) * mesh_.x.row(mesh_.faces(f, k)).transpose();
  return x;
}

Eigen::Vector3d MaterialLocator::world_position(const Eigen::Vector2d& p) const {
  int best_face = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_b;
  for (int f : grid_.candidates(p)) {
    double d2 = 0;
    const Eigen::Vector3d b = grid_.closest(f, p, d2);
    if (d2 == 0) return interpolate(f, b);
    if (d2 < best_d2) best_face = f, best_d2 = d2, best_b = b;
  }
  // A rounding error outside (a vertex kept by remeshing sits on a corner or an edge of the
  // other frame's triangles): the closest triangle of the cell is the one.
  const double cell = std::sqrt(grid_.cell_area());
  const double tolerance = 1e-9 * cell;
  if (best_face >= 0 && best_d2 <= tolerance * tolerance) return interpolate(best_face, best_b);
  // Farther outside every triangle of its cell: the closest triangle of the whole frame.
  for (int f = 0; f < mesh_.faces.rows(); ++f) {
    double d2 = 0;
    const Eigen::Vector3d b = grid_.closest(f, p, d2);
    if (d2 < best_d2) best_face = f, best_d2 = d2, best_b = b;
  }
  return interpolate(best_face, best_b);
}

core::MatX3 frame_average_velocity(const FrameMesh& current, double t_current, const FrameMesh& other,
                                   double t_other) {
  const double dt = t_current - t_other;
  core::MatX3 v = core::MatX3::Zero(current.x.rows(), 3);
  if (!(std::abs(dt) > 0)) return v;
  const MaterialLocator locate(other);
  for (int i = 0; i < current.x.rows(); ++i) {
    const Eigen::Vector3d there = locate.world_position(current.u.row(i).transpose());
    v.row(i) = ((current.x.row(i).transpose() - there) / dt).transpose();
  }
  return v;
}

}  // namespace loom::experiments::vtk
