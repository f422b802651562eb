#pragma once
// A pinhole perspective camera framed automatically on a bounding box.
#include <Eigen/Core>
#include <limits>

namespace loom::experiments::render {

struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return !(lo.x() <= hi.x()); }
  void add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void add(const Bounds& b) {
    if (!b.empty()) add(b.lo), add(b.hi);
  }
};

struct CameraParams {
  Eigen::Vector3d view = Eigen::Vector3d(1.0, -1.6, 1.1);  // direction from the scene centre to the eye
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();            // world up (opposite gravity)
  double fov_deg = 35.0;                                    // full field of view of the shorter side, deg
  double margin = 1.08;  // distance factor beyond the tight fit of the bounding box (>= 1)
};

// Projects world points to pixel coordinates of a width x height viewport.
struct Camera {
  Eigen::Vector3d eye, forward, right, up;  // orthonormal frame; forward points into the scene
  double focal_px = 1.0;                    // pixels per unit of (lateral / depth)
  double cx = 0.0, cy = 0.0;                // principal point, pixels
  // Screen position (x right, y down, pixels) and view depth (m along forward) of p.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const;
};

// The camera that looks at the centre of `bounds` from direction `view`, far enough that the
// box's corners fit the viewport (and never inside the bounding sphere). Throws loom::Error
// for a zero or non-finite view vector, empty or non-finite bounds, or a bad field of view.
Camera frame_camera(const Bounds& bounds, const CameraParams& params, int width, int height);

}  // namespace loom::experiments::render
