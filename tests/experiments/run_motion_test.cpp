// Keyframed rigid motions of handles (experiments/sim/motion).
#include <gtest/gtest.h>

#include <cmath>

#include "loom/experiments/sim/motion.hpp"

using namespace loom::experiments;

TEST(RunMotion, NoKeyframesIsTheIdentity) {
  Motion m;
  Pose p = motion_pose(m, 3.0);
  EXPECT_EQ(p.apply(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(1, 2, 3));
}

TEST(RunMotion, ImpliedRestAtTimeZeroAndHoldAfterTheLastKeyframe) {
  Motion m;
  m.interpolation = Interpolation::Linear;
  Keyframe k;
  k.time = 2.0;
  k.translate = Eigen::Vector3d(4, 0, 0);
  m.keyframes = {k};
  EXPECT_NEAR(motion_pose(m, 0.0).translate.x(), 0.0, 1e-15);
  EXPECT_NEAR(motion_pose(m, 0.5).translate.x(), 1.0, 1e-12);
  EXPECT_NEAR(motion_pose(m, 2.0).translate.x(), 4.0, 1e-12);
  EXPECT_NEAR(motion_pose(m, 9.0).translate.x(), 4.0, 1e-12);
}

TEST(RunMotion, SmoothInterpolationEasesInAndOut) {
  Motion m;
  Keyframe a, b;
  a.time = 0, b.time = 1;
  b.translate = Eigen::Vector3d(0, 1, 0);
  m.keyframes = {a, b};
  EXPECT_NEAR(motion_pose(m, 0.5).translate.y(), 0.5, 1e-12);
  EXPECT_NEAR(motion_pose(m, 0.25).translate.y(), 0.25 * 0.25 * (3 - 0.5), 1e-12);
  // zero velocity at the ends: tiny displacement near t = 0
  EXPECT_LT(motion_pose(m, 1e-3).translate.y(), 1e-5);
}

TEST(RunMotion, RotationIsSlerpedAboutTheOrigin) {
  Motion m;
  m.interpolation = Interpolation::Linear;
  Keyframe b;
  b.time = 1;
  b.rotate_axis = Eigen::Vector3d(0, 0, 1);
  b.rotate_deg = 90;
  m.keyframes = {Keyframe{}, b};
  const Eigen::Vector3d q = motion_pose(m, 0.5).apply(Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(q.x(), std::cos(M_PI / 4), 1e-12);
  EXPECT_NEAR(q.y(), std::sin(M_PI / 4), 1e-12);
  const Eigen::Vector3d e = motion_pose(m, 1.0).apply(Eigen::Vector3d(1, 0, 0));
  EXPECT_NEAR(e.x(), 0.0, 1e-12);
  EXPECT_NEAR(e.y(), 1.0, 1e-12);
}

TEST(RunMotion, TransformScalesRotatesThenTranslates) {
  Transform t;
  t.scale = 2;
  t.rotate_axis = Eigen::Vector3d(1, 0, 0);
  t.rotate_deg = 90;
  t.translate = Eigen::Vector3d(0, 0, 1);
  const Eigen::Vector3d y = apply_transform(t, Eigen::Vector3d(0, 1, 0));  // (0,2,0) -> (0,0,2) -> +z
  EXPECT_NEAR(y.x(), 0.0, 1e-12);
  EXPECT_NEAR(y.y(), 0.0, 1e-12);
  EXPECT_NEAR(y.z(), 3.0, 1e-12);
}
