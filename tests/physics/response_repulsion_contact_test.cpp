// Contact held by repulsion forces in the implicit solve (METHOD.md §5), without impact zones: a
// small sheet on a static plane settles within 2 x repulsion_thickness of it without
// penetrating; on a tilted plane it stays put with high friction and slides with μ = 0.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>

#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/obstacle_proximity.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/response/repulsion.hpp"
#include "sheet_support.hpp"

using namespace loom::physics;

namespace {
// A square plane of half-size 2 m through the origin, rotated by `tilt` (rad) about the x axis.
struct Plane {
  Eigen::MatrixXd x{4, 3};
  Eigen::MatrixXi faces{2, 3};
  Eigen::Matrix3d R;
  explicit Plane(double tilt) : R(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix()) {
    const double h = 2.0;
    const Eigen::Vector3d c[4] = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    for (int k = 0; k < 4; ++k) x.row(k) = (R * c[k]).transpose();
    faces << 0, 1, 2, 0, 2, 3;
  }
  Eigen::Vector3d normal() const { return R.col(2); }
};

struct ContactRun {
  double ke_early = 0, ke_end = 0;
  double min_height = 1e9, max_height = -1e9;  // over all vertices, along the plane normal, at the end
  double min_height_ever = 1e9;
  Eigen::Vector3d centroid_shift = Eigen::Vector3d::Zero();
  int pairs = 0, active = 0;
};

double kinetic(const State& s) {
  double e = 0;
  for (int i = 0; i < s.num_vertices(); ++i) e += 0.5 * s.mass[i] * s.v.row(i).squaredNorm();
  return e;
}

// A 0.2 m sheet laid parallel to the plane at height 0.9 d, moving towards it at 0.2 m/s, stepped `steps` times with repulsion
// and friction μ from proximity pairs rebuilt every step.
ContactRun settle(double tilt, double mu, int steps) {
  const Plane plane(tilt);
  CollisionParams cp;
  cp.friction_obstacle = mu;
  const double d = collision::proximity_distance(cp);
  Material m;
  m.damping = 0.002;
  State s = loom::test::sheet_state(6, 6, 0.2, 0.2, m);
  for (int i = 0; i < s.num_vertices(); ++i) {
    const Eigen::Vector3d local(s.x(i, 0) - 0.1, s.x(i, 1) - 0.1, 0.9 * d);
    s.x.row(i) = (plane.R * local).transpose();
    s.v.row(i) = -0.2 * plane.normal().transpose();
  }
  s.x0 = s.x;
  const Eigen::Vector3d c0 = s.x.colwise().mean().transpose();
  Integrator integ;
  collision::SweptMesh om(plane.faces, 4);
  collision::ObstacleSurface surface(loom::core::MatX3i(plane.faces), 4);
  surface.update(loom::core::MatX3(plane.x));
  collision::SweptMesh cm(s.faces, s.num_vertices());
  const Eigen::MatrixXd ov = Eigen::MatrixXd::Zero(4, 3);
  ContactRun out;
  out.ke_early = kinetic(s);
  const double dt = 0.005;
  for (int step = 0; step < steps; ++step) {
    StepInputs in;
    in.dt = dt;
    in.step_index = step;
    in.forces.gravity = Eigen::Vector3d(0, 0, -9.8);
    const Eigen::MatrixXd x = s.x;
    in.forces.repulsion_pairs =
        response::cloth_obstacle_pairs(collision::obstacle_proximity(cm, x, om, surface, plane.x, d), plane.x, ov, mu);
    in.forces.repulsion_stiffness = cp.repulsion_stiffness;
    in.forces.repulsion_thickness = cp.repulsion_thickness;
    in.forces.friction_min_slip_speed = cp.friction_min_slip_speed;
    out.pairs = static_cast<int>(in.forces.repulsion_pairs.size());
    const StepReport rep = integ.step(s, in);
    out.active = std::max(out.active, rep.active_repulsion_pairs);
    for (int i = 0; i < s.num_vertices(); ++i)
      out.min_height_ever = std::min(out.min_height_ever, plane.normal().dot(s.x.row(i).transpose()));
  }
  out.ke_end = kinetic(s);
  for (int i = 0; i < s.num_vertices(); ++i) {
    const double h = plane.normal().dot(s.x.row(i).transpose());
    out.min_height = std::min(out.min_height, h);
    out.max_height = std::max(out.max_height, h);
  }
  out.centroid_shift = s.x.colwise().mean().transpose() - c0;
  return out;
}
}  // namespace

TEST(RepulsionContact, SheetSettlesOnAPlaneHeldByRepulsion) {
  const ContactRun r = settle(0.0, 0.3, 120);
  const double d = 2 * CollisionParams{}.repulsion_thickness;
  std::printf("pairs %d, KE %.3g -> %.3g J, heights [%.4g, %.4g] m, lowest ever %.4g m\n", r.pairs, r.ke_early,
              r.ke_end, r.min_height, r.max_height, r.min_height_ever);
  EXPECT_GT(r.pairs, 0);
  EXPECT_GT(r.active, 0);                    // the penalty acted
  EXPECT_GT(r.ke_early, 1e-6);               // it was moving towards the plane
  EXPECT_LT(r.ke_end, 1e-3 * r.ke_early);    // and has settled
  EXPECT_GT(r.min_height_ever, 0.0);         // never through the plane
  EXPECT_LE(r.max_height, d);                // resting within 2 x repulsion_thickness
  EXPECT_GT(r.min_height, 0.5 * d);          // held near the penalty's onset, not squashed
}

TEST(RepulsionContact, FrictionHoldsTheSheetOnATiltedPlaneAndNoFrictionLetsItSlide) {
  const double tilt = std::atan(0.3);  // needs μ > 0.3 to stick
  const ContactRun stick = settle(tilt, 0.9, 100);
  const ContactRun slide = settle(tilt, 0.0, 100);
  std::printf("centroid shift: μ=0.9 %.4g m, μ=0 %.4g m\n", stick.centroid_shift.norm(), slide.centroid_shift.norm());
  // free sliding: s = g sinθ t²/2 = 0.35 m after 0.5 s
  EXPECT_GT(slide.centroid_shift.norm(), 0.25);
  EXPECT_LT(stick.centroid_shift.norm(), 0.05 * slide.centroid_shift.norm());
  EXPECT_GT(stick.min_height_ever, 0.0);
  EXPECT_GT(slide.min_height_ever, 0.0);
}
