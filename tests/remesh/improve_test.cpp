// The quality passes after the collapse loop (remesh/src/improve.*): ideal points, the aspect
// floor, smoothing and quality swaps, checked against their definitions and the invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>

#include "../../remesh/src/improve.hpp"
#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::remesh;
using core::ClothMesh;
using core::VertexId;

namespace {

// S = M^(1/2) of a 2x2 SPD matrix, by its eigen decomposition (independent of improve.cpp's
// closed form).
Eigen::Matrix2d sqrt_spd(const Eigen::Matrix2d& M) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(M);
  return es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
}

Eigen::Matrix2d random_metric(std::mt19937_64& rng, double max_ratio) {
  std::uniform_real_distribution<double> angle(0, M_PI), ratio(1, max_ratio), size(0.02, 0.2);
  const double h = size(rng), r = ratio(rng), a = angle(rng);
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R * Eigen::Vector2d(1 / (h * h), r * r / (h * h)).asDiagonal() * R.transpose();
}

// A hexagon star: centre vertex 0 and ring 1..6, the ring the image under M^(-1/2) of a regular
// hexagon of circumradius `radius` (so equilateral in the metric M), the centre at `centre`.
ClothMesh hexagon_star(const Eigen::Matrix2d& M, double radius, const Eigen::Vector2d& centre) {
  const Eigen::Matrix2d Si = sqrt_spd(M).inverse();
  core::TriangleSoup s;
  s.u.push_back(centre);
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3;
    s.u.push_back(Si * Eigen::Vector2d(radius * std::cos(a), radius * std::sin(a)));
  }
  for (const auto& u : s.u) s.x.emplace_back(u.x(), u.y(), 0);
  for (int k = 0; k < 6; ++k) s.tris.push_back({0, 1 + k, 1 + (k + 1) % 6});
  ClothMesh m = core::build_cloth_mesh(s);
  for (VertexId v : m.mesh().vertices()) m.sizing(v) = M;
  return m;
}

ClothMesh unit_square() {
  core::SheetSpec s;
  s.nx = s.ny = 2;
  return core::build_cloth_mesh(core::make_sheet(s));
}

}  // namespace

TEST(ImprovePasses, IdealPointOfAStarEquilateralInTheMetricIsItsCentre) {
  const std::uint64_t seed = test::test_seed(16001);
  std::cout << "seed " << seed << " (LOOM_SEED)\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> off(-0.3, 0.3);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix2d M = random_metric(rng, 20);
    const Eigen::Matrix2d Si = sqrt_spd(M).inverse();
    // The centre displaced inside the star (by at most 0.3 of the circumradius in the metric).
    ClothMesh m = hexagon_star(M, 1.0, Si * Eigen::Vector2d(off(rng), off(rng)));
    Eigen::Vector2d target;
    ASSERT_TRUE(ideal_point(m, VertexId(0), target)) << "trial " << trial;
    EXPECT_LT((sqrt_spd(M) * target).norm(), 1e-9) << "trial " << trial << ": the metric-space distance to the centre";
  }
}

TEST(ImprovePasses, IdealPointRefusesADegenerateMetric) {
  ClothMesh m = hexagon_star(Eigen::Matrix2d::Identity(), 1.0, {0.1, 0});
  m.sizing(VertexId(0)) = core::SizingTensor::Zero();
  for (VertexId v : m.mesh().vertices()) m.sizing(v) = core::SizingTensor::Zero();
  Eigen::Vector2d target;
  EXPECT_FALSE(ideal_point(m, VertexId(0), target));
}

TEST(ImprovePasses, AspectFloorIsAspectMinForTensorsTheSizingFieldCanProduce) {
  EXPECT_EQ(aspect_floor(core::SizingTensor::Identity(), 0.2), 0.2);
  // sqrt(λmin/λmax) = 0.2 exactly at the bound, and 0.1 beyond it.
  EXPECT_EQ(aspect_floor(Eigen::Vector2d(25, 1).asDiagonal().toDenseMatrix(), 0.2), 0.2);
  EXPECT_EQ(aspect_floor(Eigen::Vector2d(100, 1).asDiagonal().toDenseMatrix(), 0.2), 0.0);
  EXPECT_EQ(aspect_floor(core::SizingTensor::Zero(), 0.2), 0.0);
}

TEST(ImprovePasses, SwapGainIsTheRiseOfThePairsSmallestMetricAngle) {
  // A thin pair (i, j, k), (j, i, l) with the diagonal i-j long: the flip to k-l raises the
  // smallest angle; flipping back would lower it by the same amount.
  core::TriangleSoup s;
  s.u = {{0, 0}, {2, 0}, {1, 0.3}, {1, -0.4}};
  for (auto& u : s.u) s.x.emplace_back(u.x(), u.y(), 0);
  s.tris = {{0, 1, 2}, {1, 0, 3}};
  ClothMesh m = core::build_cloth_mesh(s);
  for (VertexId v : m.mesh().vertices()) m.sizing(v) = core::SizingTensor::Identity();
  MeshOperations ops(m, RemeshParams{});
  core::EdgeId e;
  for (core::EdgeId x : m.mesh().edges())
    if (!m.mesh().is_border(x)) e = x;
  const auto deg = [](double r) { return r * 180 / M_PI; };
  const double before = std::min(metric_min_angle({0, 0}, {2, 0}, {1, 0.3}, core::SizingTensor::Identity()),
                                 metric_min_angle({2, 0}, {0, 0}, {1, -0.4}, core::SizingTensor::Identity()));
  const double after = std::min(metric_min_angle({1, 0.3}, {1, -0.4}, {2, 0}, core::SizingTensor::Identity()),
                                metric_min_angle({1, -0.4}, {1, 0.3}, {0, 0}, core::SizingTensor::Identity()));
  EXPECT_NEAR(swap_gain(ops, e), after - before, 1e-12);
  EXPECT_GT(deg(after - before), 10);
  ASSERT_EQ(ops.flip(e), OpStatus::Done);
  core::EdgeId back;
  for (core::EdgeId x : m.mesh().edges())
    if (!m.mesh().is_border(x)) back = x;
  EXPECT_NEAR(swap_gain(ops, back), before - after, 1e-12);
  for (core::EdgeId x : m.mesh().edges()) {
    if (m.mesh().is_border(x)) EXPECT_EQ(swap_gain(ops, x), -std::numeric_limits<double>::infinity());
  }
}

TEST(ImprovePasses, RelocationNeverLowersAStarBelowTheAspectFloor) {
  // Random moves of the vertices of a remeshed square whose tensors are within the sizing
  // bound (floor = aspect_min): every accepted move leaves the star's smallest material aspect
  // at least min(aspect_min, before), and raises it or the star's smallest metric angle.
  const std::uint64_t seed = test::test_seed(16002);
  std::cout << "seed " << seed << " (LOOM_SEED)\n";
  std::mt19937_64 rng(seed);
  ClothMesh m = unit_square();
  RemeshParams p;
  p.improve.smooth_sweeps = p.improve.swap_sweeps = 0;
  remesh_static(m, p, anisotropic_metric(0.1, 0.025, 30));  // 4:1, inside aspect_min 0.2
  const core::InvariantReference ref = core::make_reference(m);
  MeshOperations ops(m, p);
  const core::Mesh& mesh = m.mesh();
  const auto star = [&](VertexId v, double& aspect, double& cosine) {
    aspect = 1;
    cosine = -1;
    for (core::HalfedgeId h : CGAL::halfedges_around_target(v, mesh)) {
      if (mesh.is_border(h)) continue;
      const auto vs = m.face_vertices(mesh.face(h));
      Eigen::Vector2d u[3];
      core::SizingTensor M = core::SizingTensor::Zero();
      for (int k = 0; k < 3; ++k) {
        u[k] = {m.u(vs[k]).x(), m.u(vs[k]).y()};
        M += m.sizing(vs[k]) / 3;
      }
      aspect = std::min(aspect, aspect_ratio(u[0], u[1], u[2]));
      cosine = std::max(cosine, metric_max_cosine(u[0], u[1], u[2], M));
    }
  };
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(m.num_vertices() - 1));
  std::normal_distribution<double> step(0, 0.01);
  long done = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const VertexId v(pick(rng));
    double a0, c0, a1, c1;
    star(v, a0, c0);
    const Eigen::Vector2d to(m.u(v).x() + step(rng), m.u(v).y() + step(rng));
    if (ops.relocate(v, to) != OpStatus::Done) continue;
    ++done;
    star(v, a1, c1);
    const double floor = std::min(a0, p.sizing.aspect_min);
    ASSERT_GE(a1, floor - 1e-12) << "trial " << trial;
    // (Rounding: the test evaluates each triangle from another starting vertex.)
    ASSERT_TRUE(std::min(a1, p.sizing.aspect_min) > floor || c1 < c0 + 1e-12) << "trial " << trial << ": no improvement";
  }
  EXPECT_GT(done, 100);
  const auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  EXPECT_LE(measure_quality(m).edge_size.max, 1.0);
}

TEST(ImprovePasses, RandomFieldsKeepFacesInvariantsAndEdgeBoundAndRaiseTheAngles) {
  // Random constant metrics (ratios 1-10, any angle): the quality passes change no face count
  // (they only move vertices and flip edges), keep the invariants and every edge <= 1, never
  // lower the smallest metric angle or the 5th percentile, bring the 5th percentile to 35° and
  // raise it by 2° where the plain remesher is below 33° (ratios over 4).
  const std::uint64_t seed = test::test_seed(16003);
  std::cout << "seed " << seed << " (LOOM_SEED)\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0, 180), ratio(1, 10);
  for (int trial = 0; trial < 8; ++trial) {
    const double r = ratio(rng), a = angle(rng);
    const MetricField metric = anisotropic_metric(0.12, 0.12 / r, a);
    const std::string what = "trial " + std::to_string(trial) + ": ratio " + std::to_string(r) + " at " + std::to_string(a);
    ClothMesh plain = unit_square(), improved = unit_square();
    const core::InvariantReference ref = core::make_reference(improved);
    RemeshParams p;
    p.improve.smooth_sweeps = p.improve.swap_sweeps = 0;
    remesh_static(plain, p, metric);
    p.improve = ImproveParams{};
    const RemeshStats st = remesh_static(improved, p, metric);
    const auto rep = core::check_invariants(improved, &ref);
    ASSERT_TRUE(rep.ok()) << what << ": " << core::format_violations(rep.violations);
    const QualityReport q0 = measure_quality(plain), q1 = measure_quality(improved);
    EXPECT_EQ(q1.triangles, q0.triangles) << what;
    EXPECT_LE(q1.edge_size.max, 1.0) << what;
    EXPECT_GE(q1.metric.min_angle_deg.min, q0.metric.min_angle_deg.min - 1e-9) << what;
    EXPECT_GE(q1.metric.min_angle_deg.p5, q0.metric.min_angle_deg.p5 - 1e-9) << what;
    EXPECT_GE(q1.metric.min_angle_deg.p5, 35.0) << what << " (issue 16's static target)";
    if (r > 4 && q0.metric.min_angle_deg.p5 < 33) {
      EXPECT_GT(st.relocations, 0) << what;
      EXPECT_GT(q1.metric.min_angle_deg.p5, q0.metric.min_angle_deg.p5 + 2) << what;
    }
  }
}

TEST(ImprovePasses, UnforcedMinimumLeavesOutOnlyTheBoundarysOwnCornerAngles) {
  // 10:1 at 45°: the square's acute corners measure 2 atan(0.1) = 11.42° in the metric, so the
  // smallest metric angle is that (a corner with one triangle); every other angle is >= 20°.
  ClothMesh m = unit_square();
  remesh_static(m, RemeshParams{}, anisotropic_metric(0.1, 0.01, 45));
  const QualityReport q = measure_quality(m);
  EXPECT_NEAR(q.metric.min_angle_deg.min, 2 * std::atan(0.1) * 180 / M_PI, 1e-6);
  EXPECT_GE(q.metric_min_angle_unforced_deg, 20.0);
  EXPECT_GE(q.metric.min_angle_deg.p5, 35.0);
  EXPECT_GE(q.edge_size.share_in_half_one, 0.9);
}

TEST(ImprovePasses, RelocationRefusesToMoveTheWorldSurfaceBeyondTheBound) {
  // A tent: a 2x2 sheet flat except its centre vertex, lifted 0.3 m and off-centre. Moving the
  // apex back to the centre improves the angles, but its new place on the old tent's slope
  // changes the surface: refused under a tight bound, done under a loose one.
  const auto tent = [] {
    core::SheetSpec s;
    s.nx = s.ny = 2;
    ClothMesh m = core::build_cloth_mesh(core::make_sheet(s));
    for (VertexId v : m.mesh().vertices()) {
      m.x(v) = core::Point3(m.u(v).x(), m.u(v).y(), 0);
      m.sizing(v) = core::SizingTensor::Identity();
      if (m.u(v).x() == 0.5 && m.u(v).y() == 0.5) {
        m.u(v) = core::Point2(0.6, 0.55);
        m.x(v) = core::Point3(0.6, 0.55, 0.3);
      }
    }
    return m;
  };
  ClothMesh m = tent();
  VertexId c;
  for (VertexId v : m.mesh().vertices())
    if (m.u(v).x() == 0.6) c = v;
  RemeshParams p;
  MeshOperations ops(m, p);
  const Eigen::Vector3d x0(m.x(c).x(), m.x(c).y(), m.x(c).z());
  EXPECT_LT(ops.star_world_deviation(c, x0), 1e-12) << "no move, no change";
  EXPECT_GT(ops.star_world_deviation(c, x0 + Eigen::Vector3d(0, 0, 0.01)), 0.009);
  p.improve.max_world_deviation = 0.001;
  EXPECT_EQ(MeshOperations(m, p).relocate(c, {0.5, 0.5}), OpStatus::WorldDeviation);
  EXPECT_EQ(m.u(c), core::Point2(0.6, 0.55)) << "a refused relocation changes nothing";
  p.improve.max_world_deviation = 1.0;
  EXPECT_EQ(MeshOperations(m, p).relocate(c, {0.5, 0.5}), OpStatus::Done);
  EXPECT_TRUE(core::check_invariants(m).ok());
  EXPECT_STREQ(to_string(OpStatus::WorldDeviation), "world_deviation");
}

TEST(ImprovePasses, DynamicRemeshingRunsThePassesOnlyWhenAskedTo) {
  // A curved sheet remeshed by its own sizing field: remesh() runs the quality passes only with
  // improve.dynamic; then they relocate, keep the invariants and the edge bound, and report the
  // world displacement they caused.
  const auto curved = [] {
    core::SheetSpec s;
    s.nx = s.ny = 3;
    ClothMesh m = core::build_cloth_mesh(core::make_sheet(s));
    RemeshParams fine;
    fine.improve.smooth_sweeps = fine.improve.swap_sweeps = 0;
    remesh_static(m, fine, anisotropic_metric(0.08, 0.03, 30));  // an irregular start
    for (VertexId v : m.mesh().vertices()) {
      const double x = m.u(v).x(), y = m.u(v).y();
      m.x(v) = core::Point3(x, y, 0.1 * std::sin(3 * x) * std::cos(2 * y));
    }
    return m;
  };
  RemeshParams p;
  p.sizing.size_min = 0.03;
  ClothMesh a = curved(), b = curved();
  const core::InvariantReference ref = core::make_reference(b);
  const RemeshStats off = loom::remesh::remesh(a, p);
  EXPECT_EQ(off.relocations, 0);
  EXPECT_EQ(off.quality_swaps, 0);
  EXPECT_EQ(off.improve_seconds, 0.0);
  p.improve.dynamic = true;
  const RemeshStats on = loom::remesh::remesh(b, p);
  EXPECT_GT(on.relocations, 10);
  EXPECT_GT(on.relocation_world_max, 0.0);
  EXPECT_LT(on.relocation_world_max, p.sizing.size_max);
  const auto rep = core::check_invariants(b, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  EXPECT_LE(measure_quality(b).edge_size.max, 1.0);
  EXPECT_GT(measure_quality(b).metric.min_angle_deg.p5, measure_quality(a).metric.min_angle_deg.p5);
}
