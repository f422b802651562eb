// Longer physics runs (METHOD.md §4, §7): a pinned hanging sheet settles and stays finite; with
// strain limits every principal stretch ends within the limits where the unlimited run exceeds
// them.
#include <gtest/gtest.h>

#include <cmath>

#include "loom/physics/integrator.hpp"
#include "loom/physics/strain_limiting.hpp"
#include "sheet_support.hpp"

using namespace loom::physics;

namespace {
// An n x n sheet in the xy plane hanging under gravity -y from its two top corners.
State hanging_sheet(int cells, Material m, double bulge) {
  State s = loom::test::sheet_state(cells, cells, 1.0, 1.0, m);
  const int top_right = s.num_vertices() - 1, top_left = top_right - cells;
  s.pinned[top_left] = s.pinned[top_right] = 1;
  // an optional out-of-plane bulge so that bending and folding take part
  for (int i = 0; i < s.num_vertices(); ++i) s.x(i, 2) = bulge * std::sin(M_PI * s.x(i, 0)) * (1 - s.x(i, 1));
  return s;
}

struct RunResult {
  double final_ke = 0, max_stretch_seen = 0, final_max_stretch = 0, final_min_stretch = 0;
  bool finite = true;
};

RunResult run(State& s, int steps, double dt, const ConstraintSolverParams& sp = {}) {
  Integrator integ(IntegratorParams{}, sp);
  StepInputs in;
  in.dt = dt;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, 0);
  RunResult r;
  for (int k = 0; k < steps; ++k) {
    in.step_index = k;
    integ.step(s, in);
    r.max_stretch_seen = std::max(r.max_stretch_seen, principal_stretch_range(s)[1]);
    r.finite = r.finite && s.x.allFinite() && s.v.allFinite();
  }
  r.final_ke = kinetic_energy(s);
  const Eigen::Vector2d range = principal_stretch_range(s);
  r.final_min_stretch = range[0], r.final_max_stretch = range[1];
  return r;
}
}  // namespace

TEST(PhysicsSlow, PinnedHangingSheetSettles) {
  Material m;  // soft, so that the sheet sags and bounces before it settles
  m.k0 = m.k2 = 40, m.k1 = 8, m.k3 = 15, m.damping = 0.005;
  // in its plane: a bulge would excite the undamped pendulum swing about the pin line
  State s = hanging_sheet(12, m, 0.0);
  const double mass = s.mass.sum();
  RunResult early = run(s, 40, 0.005);
  RunResult late = run(s, 960, 0.005);
  EXPECT_TRUE(early.finite && late.finite);
  EXPECT_GT(early.final_ke, 1e-3 * mass * 9.8) << "the sheet should be moving early on";
  EXPECT_LT(late.final_ke, 1e-3 * early.final_ke) << "not settled after 5 s";
  EXPECT_LT(late.final_max_stretch, 1.5);
  std::printf("kinetic energy after 0.2 s: %.3g J, after 5 s: %.3g J\n", early.final_ke, late.final_ke);
}

TEST(PhysicsSlow, StrainLimitsHoldWhereTheUnlimitedRunExceedsThem) {
  Material soft;
  soft.k0 = soft.k2 = 40, soft.k1 = 8, soft.k3 = 15, soft.damping = 0.002;
  State unlimited = hanging_sheet(8, soft, 0.02);
  RunResult u = run(unlimited, 60, 0.005);
  ASSERT_TRUE(u.finite);
  ASSERT_GT(u.final_max_stretch, 1.05 + 0.01) << "the unlimited sheet must exceed the limit for the test to mean anything";

  Material limited = soft;
  limited.strain_limits.enabled = true;
  limited.strain_limits.min = 0.95;
  limited.strain_limits.max = 1.05;
  State s = hanging_sheet(8, limited, 0.02);
  ConstraintSolverParams sp;
  sp.gradient_tolerance = 1e-6;
  RunResult l = run(s, 60, 0.005, sp);
  EXPECT_TRUE(l.finite);
  // the solver's tolerance (1e-6 in √A-weighted units) allows a stretch error of 1e-6/√A_min
  const double tol = sp.tolerance / std::sqrt(s.rest_area.minCoeff()) + 1e-9;
  EXPECT_LE(l.final_max_stretch, 1.05 + tol);
  EXPECT_GE(l.final_min_stretch, 0.95 - tol);
  EXPECT_LE(l.max_stretch_seen, 1.05 + tol);
}
