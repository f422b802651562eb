#include "loom/experiments/render/camera.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::experiments::render {

Eigen::Vector3d Camera::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - eye;
  const double z = d.dot(forward);
  return {cx + focal_px * d.dot(right) / z, cy - focal_px * d.dot(up) / z, z};
}

Camera frame_camera(const Bounds& bounds, const CameraParams& params, int width, int height) {
  if (bounds.empty() || !bounds.lo.allFinite() || !bounds.hi.allFinite())
    throw Error("camera: the scene has no finite geometry to frame");
  if (!params.view.allFinite() || params.view.norm() == 0.0)
    throw Error("camera: the view direction must be a non-zero finite vector");
  if (!(params.fov_deg > 1.0 && params.fov_deg < 170.0))
    throw Error("camera: field of view " + num(params.fov_deg) + " deg is outside (1, 170)");
  if (width <= 0 || height <= 0) throw Error("camera: empty viewport");
  Camera c;
  const Eigen::Vector3d centre = 0.5 * (bounds.lo + bounds.hi);
  double radius = 0.5 * (bounds.hi - bounds.lo).norm();
  if (!(radius > 0.0)) radius = 1.0;  // a single point: any scale frames it
  c.forward = -params.view.normalized();
  Eigen::Vector3d up_hint = params.up.norm() > 0 ? params.up.normalized() : Eigen::Vector3d::UnitZ();
  if (std::abs(up_hint.dot(c.forward)) > 0.999)  // looking straight along up: pick another up
    up_hint = std::abs(c.forward.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  c.right = c.forward.cross(up_hint).normalized();
  c.up = c.right.cross(c.forward).normalized();
  const double half_fov = 0.5 * params.fov_deg * M_PI / 180.0;
  const int short_side = std::min(width, height);
  c.focal_px = 0.5 * short_side / std::tan(half_fov);
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  // Smallest distance along the view at which every bounding-box corner projects inside the
  // viewport: corner offset (a right, b up, z forward) from the centre needs
  // |a| / (D + z) <= tan_x and |b| / (D + z) <= tan_y. Never closer than outside the bounding
  // sphere, so every vertex stays in front of the eye.
  const double tan_x = 0.5 * width / c.focal_px, tan_y = 0.5 * height / c.focal_px;
  double distance = radius * 1.01;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? bounds.hi.x() : bounds.lo.x(), (k & 2) ? bounds.hi.y() : bounds.lo.y(),
                                 (k & 4) ? bounds.hi.z() : bounds.lo.z());
    const Eigen::Vector3d d = corner - centre;
    const double z = d.dot(c.forward);
    distance = std::max({distance, std::abs(d.dot(c.right)) / tan_x - z, std::abs(d.dot(c.up)) / tan_y - z});
  }
  distance *= std::max(1.0, params.margin);
  c.eye = centre - distance * c.forward;
  return c;
}

}  // namespace loom::experiments::render
