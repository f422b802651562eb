#pragma once
// Scripted rigid motions (scene `motion`: keyframed poses). CGAL-free.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "loom/experiments/scene.hpp"

namespace loom::experiments {

// A rigid pose x -> translate + R x (R a rotation about the world origin).
struct Pose {
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return translate + rotation * x; }
};

// The pose of a motion at time t (s). No keyframes: the identity. When the first keyframe is
// later than t = 0, an identity keyframe at t = 0 is implied (motions start at rest where they
// were placed); after the last keyframe the last pose holds. Between keyframes translation is
// interpolated and rotation slerped, with parameter s (Linear) or 3s² - 2s³ (Smooth).
Pose motion_pose(const Motion& motion, double t);

// x_world = translate + R(rotate_axis, rotate_deg) (scale x)   (scene `transform`).
Eigen::Vector3d apply_transform(const Transform& tr, const Eigen::Vector3d& x);

}  // namespace loom::experiments
