#pragma once
// Scripted rigid motions (scene `motion`: keyframed poses). CGAL-free.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "loom/experiments/scene.hpp"

namespace loom::experiments {

// A pose x -> translate + scale R x (R a rotation about the world origin, scale >= 0).
struct Pose {
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  double scale = 1.0;
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return translate + scale * (rotation * x); }
  // The inverse map; scale 0 has none (throws loom::Error).
  Eigen::Vector3d apply_inverse(const Eigen::Vector3d& y) const;
};

// The pose of a motion at time t (s). No keyframes: the identity.
// Linear / Smooth: when the first keyframe is later than t = 0, an identity keyframe at t = 0 is
// implied (motions start at rest where they were placed); after the last keyframe the last pose
// holds. Between keyframes translation and scale are interpolated and rotation slerped, with
// parameter s (Linear) or 3s² - 2s³ (Smooth).
// CatmullRom (ARCSIM_FORMAT.md §3.2): eight channels (translation, scale, the quaternion
// (cos α/2, sin α/2 â) of each keyframe) on a cubic Hermite spline; a keyframe's tangent is its
// explicit velocity, else (x_{i+1} - x_{i-1}) / (t_{i+1} - t_{i-1}), zero at the first and last
// keyframe; the segment is the one whose end is the first keyframe later than t; before the
// first keyframe and from the last on the end pose holds. The interpolated quaternion is
// normalised for use.
Pose motion_pose(const Motion& motion, double t);

// A keyframe's rotation as the quaternion (w, x, y, z) = (cos α/2, sin α/2 â) that catmull_rom
// interpolates component by component (angle 0: exactly (1, 0, 0, 0)).
Eigen::Vector4d keyframe_quaternion(const Keyframe& k);

// x_world = translate + R(rotate_axis, rotate_deg) (scale x)   (scene `transform`).
Eigen::Vector3d apply_transform(const Transform& tr, const Eigen::Vector3d& x);

}  // namespace loom::experiments
