// Keyframed rigid motions of handles and obstacles.
#include "loom/experiments/sim/motion.hpp"

#include <cmath>

namespace loom::experiments {

namespace {
Eigen::Quaterniond rotation_of(const Eigen::Vector3d& axis, double deg) {
  if (deg == 0.0 || axis.norm() == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()));
}
Pose pose_of(const Keyframe& k) { return {k.translate, rotation_of(k.rotate_axis, k.rotate_deg)}; }
}  // namespace

Pose motion_pose(const Motion& m, double t) {
  if (m.keyframes.empty()) return {};
  std::vector<Keyframe> keys = m.keyframes;
  if (keys.front().time > 0) keys.insert(keys.begin(), Keyframe{});  // implied identity at t = 0
  if (t <= keys.front().time) return pose_of(keys.front());
  if (t >= keys.back().time) return pose_of(keys.back());
  std::size_t i = 1;
  while (keys[i].time < t) ++i;
  const Keyframe &a = keys[i - 1], &b = keys[i];
  double s = (t - a.time) / (b.time - a.time);
  if (m.interpolation == Interpolation::Smooth) s = s * s * (3 - 2 * s);
  const Pose pa = pose_of(a), pb = pose_of(b);
  return {(1 - s) * pa.translate + s * pb.translate, pa.rotation.slerp(s, pb.rotation)};
}

Eigen::Vector3d apply_transform(const Transform& tr, const Eigen::Vector3d& x) {
  return tr.translate + rotation_of(tr.rotate_axis, tr.rotate_deg) * (tr.scale * x);
}

}  // namespace loom::experiments
