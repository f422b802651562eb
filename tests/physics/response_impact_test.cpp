// Impact zones: every impact found by CCD is resolved, the cloth ends at least δ from what it
// hit along the contact normal, pins never move, and velocities follow the position changes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "loom/core/primitives.hpp"
#include "loom/core/sheet.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"
#include "loom/physics/response/impact_zones.hpp"
#include "loom/physics/soup_arrays.hpp"
#include "loom/physics/state.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::physics;
using namespace loom::physics::response;

namespace {

State sheet_state(int nx, double size, const Eigen::Vector3d& offset) {
  core::SheetSpec spec;
  spec.nx = spec.ny = nx;
  spec.width = spec.height = size;
  core::MeshArrays a = arrays_from_soup(core::make_sheet(spec));
  for (int i = 0; i < a.x.rows(); ++i) a.x.row(i) += offset.transpose();
  a.x0 = a.x;
  State s = build_state(a, Material{});
  return s;
}

ObstacleStep static_obstacle(const core::TriangleSoup& soup, const Eigen::Vector3d& offset) {
  ObstacleStep o;
  o.x0.resize(static_cast<int>(soup.x.size()), 3);
  for (int i = 0; i < o.x0.rows(); ++i) o.x0.row(i) = (soup.x[i] + offset).transpose();
  o.x1 = o.x0;
  o.faces.resize(static_cast<int>(soup.tris.size()), 3);
  for (int i = 0; i < o.faces.rows(); ++i) o.faces.row(i) << soup.tris[i][0], soup.tris[i][1], soup.tris[i][2];
  return o;
}

int penetrations(const State& s, const std::vector<ObstacleStep>& obs) {
  Eigen::MatrixXd x = s.x;
  Eigen::MatrixXi f = s.faces;
  collision::SweptMesh cm(f, static_cast<int>(x.rows()));
  int n = static_cast<int>(collision::self_intersecting_face_pairs(cm, x).size());
  for (const auto& o : obs) {
    collision::SweptMesh om(Eigen::MatrixXi(o.faces), static_cast<int>(o.x1.rows()));
    n += static_cast<int>(collision::intersecting_face_pairs(cm, x, om, Eigen::MatrixXd(o.x1)).size());
  }
  return n;
}

}  // namespace

TEST(ImpactZones, SheetFallingThroughBoxTopIsStopped) {
  // A 4x4 sheet moves from 1 cm above a box's top face to 3 cm inside it in one step.
  State s = sheet_state(4, 0.2, Eigen::Vector3d(-0.1, -0.1, 0.01));
  std::vector<ObstacleStep> obs = {static_obstacle(core::make_box(Eigen::Vector3d(1, 1, 0.2)), Eigen::Vector3d(0, 0, -0.1))};
  const double dt = 0.005;
  s.x0 = s.x;
  s.v.setZero();
  s.v.col(2).setConstant(-0.04 / dt);
  s.x = s.x0 + dt * s.v;
  // Wholly inside the box at the end of the step: no surface intersection, but CCD sees it.
  ASSERT_FALSE(find_impacts(s.x0, s.x, s.faces, obs, true, {}).empty());
  CollisionParams cp;
  ImpactZoneReport r = resolve_impacts(s, obs, dt, cp, ConstraintSolverParams{}, collision::CcdParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.impacts, 0);
  EXPECT_EQ(penetrations(s, obs), 0);
  EXPECT_TRUE(find_impacts(s.x0, s.x, s.faces, obs, true, {}).empty());
  for (int i = 0; i < s.num_vertices(); ++i) {
    EXPECT_GE(s.x(i, 2), cp.projection_thickness * (1 - 1e-3)) << "vertex " << i;
    // velocity consistent with the corrected motion
    EXPECT_NEAR(s.v(i, 2), (s.x(i, 2) - s.x0(i, 2)) / dt, 1e-9);
  }
}

TEST(ImpactZones, SelfIntersectingStepIsResolved) {
  // Two parallel sheets in one state: the upper falls through the lower in one step.
  State a = sheet_state(3, 0.1, Eigen::Vector3d(0, 0, 0));
  State b = sheet_state(3, 0.1, Eigen::Vector3d(0.013, 0.017, 0.01));
  const int na = a.num_vertices();
  State s = a;
  s.x.conservativeResize(na + b.num_vertices(), 3);
  s.x.bottomRows(b.num_vertices()) = b.x;
  s.x0 = s.x;
  s.v = MatX3::Zero(s.x.rows(), 3);
  s.mass.conservativeResize(s.x.rows());
  s.mass.tail(b.num_vertices()) = b.mass;
  s.pinned.resize(s.x.rows(), 0);
  s.faces.conservativeResize(a.num_faces() + b.num_faces(), 3);
  s.faces.bottomRows(b.num_faces()) = b.faces.array() + na;
  const double dt = 0.005;
  for (int i = na; i < s.num_vertices(); ++i) s.v(i, 2) = -0.02 / dt;
  s.x = s.x0 + dt * s.v;
  ASSERT_FALSE(find_impacts(s.x0, s.x, s.faces, {}, true, {}).empty());
  CollisionParams cp;
  ImpactZoneReport r = resolve_impacts(s, {}, dt, cp, ConstraintSolverParams{}, collision::CcdParams{});
  EXPECT_TRUE(r.converged) << r.rounds << " rounds";
  EXPECT_EQ(penetrations(s, {}), 0);
  EXPECT_TRUE(find_impacts(s.x0, s.x, s.faces, {}, true, {}).empty());
  // Every upper vertex that ends over a lower triangle (in the xy projection) is above it.
  int over = 0;
  for (int i = na; i < s.num_vertices(); ++i) {
    Eigen::Vector2d p = s.x.row(i).head<2>().transpose();
    for (int f = 0; f < a.num_faces(); ++f) {
      Eigen::Vector3d A = s.x.row(s.faces(f, 0)), B = s.x.row(s.faces(f, 1)), C = s.x.row(s.faces(f, 2));
      Eigen::Matrix2d T;
      T << (B - A).head<2>(), (C - A).head<2>();
      Eigen::Vector2d l = T.inverse() * (p - A.head<2>());
      if (l.minCoeff() < 0 || l.sum() > 1) continue;
      double z = A.z() + l.x() * (B.z() - A.z()) + l.y() * (C.z() - A.z());
      EXPECT_GT(s.x(i, 2), z) << "upper vertex " << i << " went through lower face " << f;
      ++over;
      break;
    }
  }
  EXPECT_GT(over, 3);
}

TEST(ImpactZones, PinnedVerticesNeverMove) {
  State s = sheet_state(3, 0.2, Eigen::Vector3d(-0.1, -0.1, 0.01));
  s.pinned.assign(s.num_vertices(), 0);
  s.pinned[0] = 1;
  std::vector<ObstacleStep> obs = {static_obstacle(core::make_box(Eigen::Vector3d(1, 1, 0.2)), Eigen::Vector3d(0, 0, -0.1))};
  const double dt = 0.005;
  s.x0 = s.x;
  for (int i = 1; i < s.num_vertices(); ++i) s.x(i, 2) -= 0.03;
  Eigen::RowVector3d pin = s.x.row(0);
  ImpactZoneReport r = resolve_impacts(s, obs, dt, CollisionParams{}, ConstraintSolverParams{}, collision::CcdParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(s.x.row(0), pin);
  EXPECT_EQ(penetrations(s, obs), 0);
}

TEST(ImpactZones, RandomDropsOntoSphereNeverPenetrate) {
  const auto seed = loom::test::test_seed(2024);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<ObstacleStep> obs = {static_obstacle(core::make_sphere(0.3, 8, 16), Eigen::Vector3d::Zero())};
  for (int trial = 0; trial < 6; ++trial) {
    State s = sheet_state(4, 0.3, Eigen::Vector3d(-0.15 + 0.05 * U(rng), -0.15 + 0.05 * U(rng), 0.305));
    const double dt = 0.005;
    s.x0 = s.x;
    for (int i = 0; i < s.num_vertices(); ++i)
      s.v.row(i) = Eigen::RowVector3d(0.5 * U(rng), 0.5 * U(rng), -4.0 + U(rng));
    s.x = s.x0 + dt * s.v;
    ImpactZoneReport r = resolve_impacts(s, obs, dt, CollisionParams{}, ConstraintSolverParams{}, collision::CcdParams{});
    EXPECT_TRUE(r.converged) << "trial " << trial;
    EXPECT_EQ(penetrations(s, obs), 0) << "trial " << trial;
  }
}

namespace {

// A 2 x 2 m plate at height z0 -> z1 over the step, its faces' normals along +z (up) or -z.
ObstacleStep moving_plate(double z0, double z1, bool up) {
  ObstacleStep o;
  o.x0.resize(4, 3);
  o.x0 << -1, -1, z0, 1, -1, z0, 1, 1, z0, -1, 1, z0;
  o.x1 = o.x0;
  o.x1.col(2).setConstant(z1);
  o.faces.resize(2, 3);
  if (up) o.faces << 0, 1, 2, 0, 2, 3;
  else o.faces << 0, 2, 1, 0, 3, 2;
  return o;
}

}  // namespace

TEST(ImpactZones, InfeasibleZonesStopAfterTheFailedRoundsBound) {
  // A vice: a plate facing down sweeps from 1 cm above a resting sheet to 1 cm below it while a
  // plate facing up sweeps from 1 cm below to 1 cm above. Every sheet vertex must end below the
  // first and above the second: the zone constraints contradict each other by 2 cm, so every
  // zone solve leaves a violation far above δ.
  const std::vector<ObstacleStep> obs = {moving_plate(0.01, -0.01, false), moving_plate(-0.01, 0.01, true)};
  const double dt = 0.01;
  CollisionParams cp;
  {
    State s = sheet_state(2, 0.2, Eigen::Vector3d(-0.1, -0.1, 0));
    ImpactZoneReport r = resolve_impacts(s, obs, dt, cp, ConstraintSolverParams{}, collision::CcdParams{});
    EXPECT_FALSE(r.converged);
    EXPECT_TRUE(r.failed_solves);
    EXPECT_EQ(r.rounds, cp.impact_zone_failed_rounds) << "stops after impact_zone_failed_rounds failed rounds";
    EXPECT_GT(r.worst_violation, cp.projection_thickness);
  }
  {
    // With the bound above the rounds cap, the loop spends every round as before.
    cp.impact_zone_failed_rounds = 1000;
    cp.impact_zone_rounds = 7;
    State s = sheet_state(2, 0.2, Eigen::Vector3d(-0.1, -0.1, 0));
    ImpactZoneReport r = resolve_impacts(s, obs, dt, cp, ConstraintSolverParams{}, collision::CcdParams{});
    EXPECT_FALSE(r.converged);
    EXPECT_FALSE(r.failed_solves);
    EXPECT_EQ(r.rounds, 7);
  }
}

TEST(ImpactZones, FeasibleZonesAreNotCutShortByTheFailedRoundsBound) {
  // One plate only: the same sweep is resolvable, and the bound of one failed round changes nothing.
  const std::vector<ObstacleStep> obs = {moving_plate(-0.01, 0.01, true)};
  CollisionParams cp;
  cp.impact_zone_failed_rounds = 1;
  State s = sheet_state(2, 0.2, Eigen::Vector3d(-0.1, -0.1, 0));
  ImpactZoneReport r = resolve_impacts(s, obs, 0.01, cp, ConstraintSolverParams{}, collision::CcdParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.failed_solves);
  EXPECT_EQ(penetrations(s, obs), 0);
  for (int i = 0; i < s.num_vertices(); ++i) EXPECT_GE(s.x(i, 2), 0.01 + cp.projection_thickness * (1 - 1e-3)) << i;
}
