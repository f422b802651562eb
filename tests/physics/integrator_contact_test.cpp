// Contact iterations (IntegratorParams::contact_iterations): a sheet hit by a plane that moves
// further per step (20 mm) than the repulsion distance (10 mm). With one linearised step the
// cubic penalty's tangent under-predicts the push and the sheet falls behind into the plane
// (the impact zones would have to catch it every step); iterated to the nonlinear solution it
// rides in front of the plane, and the iteration converges. Friction's normal force is the one
// the step transmits (the penalty at the inertial predictor and at each iterate): a sheet riding
// the plane presses with its weight only, so Coulomb friction stops its slide where it should.
#include <gtest/gtest.h>

#include <cstdio>

#include "loom/physics/collision/obstacle_proximity.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/response/repulsion.hpp"
#include "sheet_support.hpp"

using namespace loom::physics;
using loom::core::MatX3;
using loom::core::MatX3i;

namespace {
struct Pushed {
  double min_gap = 1e9;        // smallest height above the plane at a step end, after the start-up
  double last_correction = 0;  // the last step's final contact correction (m/s)
  int iterations = 0;          // contact iterations of the last step
  int total_iterations = 0;    // contact iterations over the run
  double slide = 0;            // distance slid along x over the run (m)
};

// The plane z = h(t) rises at `speed` under gravity; the sheet starts `start_gap` above it with
// vertical velocity `initial_vz` and slides sideways at 0.5 m/s (friction decides how long).
Pushed push(int contact_iterations, double mu, double speed, int steps, double initial_vz, double start_gap,
            double trust_region = IntegratorParams{}.contact_trust_region) {
  const double dt = 0.005;
  CollisionParams cp;
  cp.friction_obstacle = mu;
  const double d = collision::proximity_distance(cp);
  State s = loom::test::sheet_state(6, 6, 0.2, 0.2, Material{});
  for (int i = 0; i < s.num_vertices(); ++i) {
    s.x(i, 2) = start_gap;
    s.v.row(i) << 0.5, 0, initial_vz;
  }
  s.x0 = s.x;
  MatX3i faces(2, 3);
  faces << 0, 1, 2, 0, 2, 3;
  auto plane_at = [&](double t) {
    MatX3 p(4, 3);
    const double h = speed * t;
    p << -5, -5, h, 5, -5, h, 5, 5, h, -5, 5, h;
    return p;
  };
  collision::ObstacleSurface surface(faces, 4);
  collision::SweptMesh cm(s.faces, s.num_vertices()), om(Eigen::MatrixXi(faces), 4);
  IntegratorParams ip;
  ip.contact_iterations = contact_iterations;
  ip.contact_trust_region = trust_region;
  Integrator integ(ip);
  const double x_start = s.x.col(0).mean();
  Pushed out;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const MatX3 start = plane_at(t), end = plane_at(t + dt);
    surface.update(end);
    StepInputs in;
    in.dt = dt;
    in.step_index = k;
    in.forces.gravity = Eigen::Vector3d(0, 0, -9.8);
    const auto prox = collision::obstacle_proximity(cm, Eigen::MatrixXd(s.x), om, surface, Eigen::MatrixXd(end),
                                                    d + speed * dt);
    in.forces.repulsion_pairs =
        response::cloth_obstacle_pairs(prox, end, MatX3::Constant(4, 3, 0).rowwise() + Eigen::RowVector3d(0, 0, speed), mu);
    in.forces.repulsion_stiffness = cp.repulsion_stiffness;
    in.forces.repulsion_thickness = cp.repulsion_thickness;
    in.forces.friction_min_slip_speed = cp.friction_min_slip_speed;
    const StepReport r = integ.step(s, in);
    out.iterations = r.contact_iterations;
    out.total_iterations += r.contact_iterations;
    out.last_correction = r.contact_correction;
    for (int i = 0; i < s.num_vertices(); ++i) out.min_gap = std::min(out.min_gap, s.x(i, 2) - (t + dt) * speed);
  }
  out.slide = s.x.col(0).mean() - x_start;
  return out;
}
}  // namespace

TEST(IntegratorContact, IteratedPenaltyKeepsTheSheetAheadOfAFastPlane) {
  // The sheet at rest, hit by the plane at 4 m/s (20 mm a step): the first steps need the full push.
  const Pushed linear = push(0, 0.0, 4.0, 40, 0.0, 0.005);
  const Pushed iterated = push(8, 0.0, 4.0, 40, 0.0, 0.005);
  std::printf("min gap: linearised %.4g m, iterated %.4g m (%d iterations, last correction %.3g m/s)\n",
              linear.min_gap, iterated.min_gap, iterated.iterations, iterated.last_correction);
  EXPECT_LT(linear.min_gap, 0.0) << "one linearised step lets the plane overtake the sheet";
  EXPECT_GT(iterated.min_gap, 0.0) << "the iterated penalty keeps it in front";
  EXPECT_LE(iterated.last_correction, IntegratorParams{}.contact_tolerance) << "converged";
}

TEST(IntegratorContact, FrictionUsesTheNormalForceTheStepTransmits) {
  // Riding on the plane at its speed, the sheet presses on it with its weight only, so Coulomb
  // friction stops a 0.5 m/s slide after v²/(2 μ g) = 4.25 cm (μ = 0.3). A normal force taken
  // at the deep violation the plane's motion predicts would stop it within a step or two.
  const Pushed slippery = push(8, 0.0, 3.0, 40, 3.0, 0.0098), rough = push(8, 0.3, 3.0, 40, 3.0, 0.0098);
  std::printf("slide over 0.2 s: mu 0 %.4g m, mu 0.3 %.4g m (Coulomb: %.4g m)\n", slippery.slide, rough.slide,
              0.25 / (2 * 0.3 * 9.8));
  EXPECT_NEAR(slippery.slide, 0.5 * 0.2, 0.005);
  EXPECT_NEAR(rough.slide, 0.25 / (2 * 0.3 * 9.8), 0.15 * 0.25 / (2 * 0.3 * 9.8));
}

TEST(IntegratorContact, TrustRegionEndsIterationsWhoseCorrectionLeavesThePenaltyRange) {
  // The fast plane's first steps need corrections of a few mm, within the default trust region
  // (10 x the 10 mm penalty range) but far beyond a region of 1e-4 x the range (1 µm): there the
  // first correction is refused and every step keeps the linearised Δv, bit for bit.
  const Pushed linear = push(0, 0.0, 4.0, 10, 0.0, 0.005);
  const Pushed tight = push(8, 0.0, 4.0, 10, 0.0, 0.005, 1e-4);
  const Pushed iterated = push(8, 0.0, 4.0, 10, 0.0, 0.005);
  EXPECT_EQ(tight.total_iterations, 0);
  EXPECT_EQ(tight.min_gap, linear.min_gap);
  EXPECT_EQ(tight.slide, linear.slide);
  EXPECT_GT(iterated.total_iterations, 0);
  EXPECT_GT(iterated.min_gap, linear.min_gap);
}
