// Keyframed motions of handles and obstacles.
#include "loom/experiments/sim/motion.hpp"

#include <array>
#include <cmath>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::experiments {

namespace {
Eigen::Quaterniond rotation_of(const Eigen::Vector3d& axis, double deg) {
  if (deg == 0.0 || axis.norm() == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()));
}
Pose pose_of(const Keyframe& k) { return {k.translate, rotation_of(k.rotate_axis, k.rotate_deg), k.scale}; }

// The eight spline channels of a keyframe: translation (3), scale, quaternion (w, x, y, z).
using Channels = Eigen::Matrix<double, 8, 1>;
Channels channels_of(const Keyframe& k) {
  Channels c;
  c << k.translate, k.scale, keyframe_quaternion(k);
  return c;
}
Pose pose_of_channels(const Channels& c) {
  Eigen::Quaterniond q(c[4], c[5], c[6], c[7]);
  const double n = q.norm();
  q = n > 0 ? Eigen::Quaterniond(q.coeffs() / n) : Eigen::Quaterniond::Identity();
  return {c.head<3>(), q, c[3]};
}

Pose catmull_rom_pose(const std::vector<Keyframe>& keys, double t) {
  const std::size_t n = keys.size();
  if (t < keys.front().time) return pose_of_channels(channels_of(keys.front()));
  if (t >= keys.back().time) return pose_of_channels(channels_of(keys.back()));
  std::size_t i1 = 1;  // first keyframe later than t
  while (keys[i1].time <= t) ++i1;
  const std::size_t i0 = i1 - 1;
  auto tangent = [&](std::size_t i) -> Channels {
    Channels d = Channels::Zero();
    if (keys[i].velocity_given) {
      d.head<3>() = keys[i].velocity.translate;
      d[3] = keys[i].velocity.scale;
    } else if (i > 0 && i + 1 < n) {
      d = (channels_of(keys[i + 1]) - channels_of(keys[i - 1])) / (keys[i + 1].time - keys[i - 1].time);
    }
    return d;
  };
  const double d = keys[i1].time - keys[i0].time, s = (t - keys[i0].time) / d;
  const double s2 = s * s, s3 = s2 * s;
  const Channels x = (2 * s3 - 3 * s2 + 1) * channels_of(keys[i0]) + (-2 * s3 + 3 * s2) * channels_of(keys[i1]) +
                     d * ((s3 - 2 * s2 + s) * tangent(i0) + (s3 - s2) * tangent(i1));
  return pose_of_channels(x);
}
}  // namespace

Eigen::Vector4d keyframe_quaternion(const Keyframe& k) {
  const double a = k.rotate_deg * M_PI / 180.0;
  const Eigen::Vector3d axis = k.rotate_deg == 0.0 ? Eigen::Vector3d::Zero() : k.rotate_axis.normalized();
  Eigen::Vector4d q;
  q << std::cos(a / 2), std::sin(a / 2) * axis;
  return q;
}

Eigen::Vector3d Pose::apply_inverse(const Eigen::Vector3d& y) const {
  if (!(scale > 0)) throw Error("a pose with scale " + num(scale) + " has no inverse");
  return rotation.conjugate() * ((y - translate) / scale);
}

Pose motion_pose(const Motion& m, double t) {
  if (m.keyframes.empty()) return {};
  if (m.interpolation == Interpolation::CatmullRom) return catmull_rom_pose(m.keyframes, t);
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
  return {(1 - s) * pa.translate + s * pb.translate, pa.rotation.slerp(s, pb.rotation),
          (1 - s) * pa.scale + s * pb.scale};
}

Eigen::Vector3d apply_transform(const Transform& tr, const Eigen::Vector3d& x) {
  return tr.translate + rotation_of(tr.rotate_axis, tr.rotate_deg) * (tr.scale * x);
}

}  // namespace loom::experiments
