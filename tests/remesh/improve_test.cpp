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

// A curved sheet with an irregular anisotropic mesh, for dynamic remeshing by its own sizing field.
ClothMesh curved_sheet() {
  core::SheetSpec s;
  s.nx = s.ny = 3;
  ClothMesh m = core::build_cloth_mesh(core::make_sheet(s));
  RemeshParams fine;
  fine.improve.smooth_sweeps = fine.improve.swap_sweeps = fine.improve.collapse_sweeps = 0;
  remesh_static(m, fine, anisotropic_metric(0.08, 0.03, 30));  // an irregular start
  for (VertexId v : m.mesh().vertices()) {
    const double x = m.u(v).x(), y = m.u(v).y();
    m.x(v) = core::Point3(x, y, 0.1 * std::sin(3 * x) * std::cos(2 * y));
  }
  return m;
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
    if (m.mesh().is_border(x)) {
      EXPECT_EQ(swap_gain(ops, x), -std::numeric_limits<double>::infinity());
    }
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
  p.improve.smooth_sweeps = p.improve.swap_sweeps = p.improve.collapse_sweeps = 0;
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
  // Random constant metrics (ratios 1-10, any angle): the quality passes add no faces (corner
  // splits add two each, worst-element collapses remove some: the issue asks for no more faces
  // than the plain remesher), keep the invariants and every edge <= 1, never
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
    p.improve.smooth_sweeps = p.improve.swap_sweeps = p.improve.collapse_sweeps = 0;
    remesh_static(plain, p, metric);
    p.improve = ImproveParams{};
    const RemeshStats st = remesh_static(improved, p, metric);
    const auto rep = core::check_invariants(improved, &ref);
    ASSERT_TRUE(rep.ok()) << what << ": " << core::format_violations(rep.violations);
    const QualityReport q0 = measure_quality(plain), q1 = measure_quality(improved);
    EXPECT_LE(q1.triangles, q0.triangles) << what;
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
  const Eigen::Vector2d u0(0.6, 0.55);
  const Eigen::Vector3d x0(m.x(c).x(), m.x(c).y(), m.x(c).z());
  EXPECT_EQ(ops.star_world_deviation(c, u0, x0), 0.0) << "no move, no change";
  EXPECT_NEAR(ops.star_world_deviation(c, u0, x0 + Eigen::Vector3d(0, 0, 0.01)), 0.01, 1e-15)
      << "lifted in place: the gap at its own material point";
  p.improve.max_world_deviation = 0.001;
  EXPECT_EQ(MeshOperations(m, p).relocate(c, {0.5, 0.5}), OpStatus::WorldDeviation);
  EXPECT_EQ(m.u(c), core::Point2(0.6, 0.55)) << "a refused relocation changes nothing";
  p.improve.max_world_deviation = 1.0;
  EXPECT_EQ(MeshOperations(m, p).relocate(c, {0.5, 0.5}), OpStatus::Done);
  EXPECT_TRUE(core::check_invariants(m).ok());
  EXPECT_STREQ(to_string(OpStatus::WorldDeviation), "world_deviation");
}

TEST(ImprovePasses, RelocationRefusesToChangeTheStrainBeyondTheBound) {
  // A 4x4 sheet folded isometrically by 150° along u_x = 0.5: every face has principal
  // stretches 1. The fold's middle vertex, which sits off-centre on the fold line, moved a
  // little off it toward the centre (a move the angles welcome), would make the faces that then
  // straddle the fold chords across it, compressed: refused even with the gap bound loosened.
  // On the same sheet mapped affinely (stretches 1.5 and 0.8 everywhere) the same move changes
  // no stretch and is done.
  const double a = 150 * M_PI / 180;
  const auto make = [&](bool folded) {
    core::SheetSpec s;
    s.nx = s.ny = 4;
    ClothMesh m = core::build_cloth_mesh(core::make_sheet(s));
    for (VertexId v : m.mesh().vertices()) {
      const double x = m.u(v).x(), y = m.u(v).y(), d = x - 0.5;
      m.x(v) = folded ? (d <= 0 ? core::Point3(x, y, 0) : core::Point3(0.5 + d * std::cos(a), y, d * std::sin(a)))
                      : core::Point3(1.5 * x, 0.8 * y, 0);
      m.sizing(v) = core::SizingTensor::Identity() * 4;
    }
    for (VertexId v : m.mesh().vertices())  // the middle vertex off-centre along the fold line
      if (m.u(v).x() == 0.5 && m.u(v).y() == 0.5) {
        m.u(v) = core::Point2(0.5, 0.56);
        m.x(v) = folded ? core::Point3(0.5, 0.56, 0) : core::Point3(0.75, 0.8 * 0.56, 0);
      }
    return m;
  };
  const auto middle = [](const ClothMesh& m) {
    for (VertexId v : m.mesh().vertices())
      if (m.u(v).x() == 0.5 && m.u(v).y() == 0.56) return v;
    return VertexId();
  };
  RemeshParams p;
  p.improve.max_world_deviation = 1.0;  // the strain bound decides
  p.improve.max_strain_change = 0.03;
  {
    ClothMesh m = make(true);
    const VertexId c = middle(m);
    MeshOperations ops(m, p);
    const auto [lo, hi] = ops.star_stretch_range(c);
    EXPECT_NEAR(lo, 1.0, 1e-12);
    EXPECT_NEAR(hi, 1.0, 1e-12);
    const Eigen::Vector2d to(0.47, 0.5);
    const Eigen::Vector3d x_to(0.47, 0.5, 0);  // on the flat side, where relocate interpolates it
    const auto [lo_new, hi_new] = ops.star_stretch_range(c, to, x_to);
    std::cout << "moved off the fold by 0.03: stretches " << lo_new << " - " << hi_new << "\n";
    EXPECT_LT(lo_new, 1 - p.improve.max_strain_change) << "the straddling faces are compressed";
    EXPECT_EQ(ops.relocate(c, to), OpStatus::StrainChange);
    EXPECT_EQ(m.u(c), core::Point2(0.5, 0.56)) << "a refused relocation changes nothing";
    RemeshParams loose = p;
    loose.improve.max_strain_change = 1.0;
    EXPECT_EQ(MeshOperations(m, loose).relocate(c, to), OpStatus::Done);
    EXPECT_TRUE(core::check_invariants(m).ok());
  }
  {
    ClothMesh m = make(false);
    const VertexId c = middle(m);
    MeshOperations ops(m, p);
    const auto [lo, hi] = ops.star_stretch_range(c);
    EXPECT_NEAR(lo, 0.8, 1e-12);
    EXPECT_NEAR(hi, 1.5, 1e-12);
    EXPECT_EQ(ops.relocate(c, {0.47, 0.5}), OpStatus::Done);
    const auto [lo_new, hi_new] = ops.star_stretch_range(c);
    EXPECT_NEAR(lo_new, 0.8, 1e-12);
    EXPECT_NEAR(hi_new, 1.5, 1e-12);
  }
  EXPECT_STREQ(to_string(OpStatus::StrainChange), "strain_change");
}

TEST(ImprovePasses, DynamicRemeshingRunsThePassesOnlyWhenAskedTo) {
  // A curved sheet remeshed by its own sizing field: remesh() runs the quality passes with
  // improve.dynamic (the default) and not without; they relocate, keep the invariants and the
  // edge bound, and report the world displacement they caused.
  RemeshParams p;
  p.sizing.size_min = 0.03;
  ClothMesh a = curved_sheet(), b = curved_sheet();
  const core::InvariantReference ref = core::make_reference(b);
  p.improve.dynamic = false;
  const RemeshStats off = loom::remesh::remesh(a, p);
  EXPECT_EQ(off.relocations, 0);
  EXPECT_EQ(off.quality_swaps, 0);
  EXPECT_EQ(off.corner_splits, 0);
  EXPECT_EQ(off.improve_seconds, 0.0);
  p.improve.dynamic = true;
  EXPECT_EQ(RemeshParams{}.improve.dynamic, true);
  const RemeshStats on = loom::remesh::remesh(b, p);
  EXPECT_GT(on.relocations, 10);
  EXPECT_GT(on.relocation_world_max, 0.0);
  EXPECT_LT(on.relocation_world_max, p.sizing.size_max);
  const auto rep = core::check_invariants(b, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  EXPECT_LE(measure_quality(b).edge_size.max, 1.0);
  EXPECT_GT(measure_quality(b).metric.min_angle_deg.p5, measure_quality(a).metric.min_angle_deg.p5);
}

TEST(ImprovePasses, DynamicRemeshingSmoothsBelowDynamicBelowDegOnly) {
  // remesh() takes its smoothing threshold from dynamic_below_deg, not smooth_below_deg: with
  // the dynamic one at 0 only stars below the aspect floor can move, whatever the static one
  // says; with it at 40 the same sheet moves many more vertices.
  const auto relocations = [](double static_deg, double dynamic_deg) {
    RemeshParams p;
    p.sizing.size_min = 0.03;
    p.improve.dynamic = true;
    p.improve.smooth_below_deg = static_deg;
    p.improve.dynamic_below_deg = dynamic_deg;
    ClothMesh m = curved_sheet();
    return loom::remesh::remesh(m, p).relocations;
  };
  const long none = relocations(0, 0);
  EXPECT_EQ(relocations(60, 0), none) << "smooth_below_deg does not act in dynamic remeshing";
  EXPECT_GT(relocations(0, 40), none + 10);
  EXPECT_EQ(relocations(0, 40), relocations(60, 40));
}

namespace {

const auto no_flips = [](MeshOperations&, std::vector<core::FaceId>, long&) { return 0L; };

// The corner triangle's smallest angle but the corner's own (deg), for a forced corner v.
double corner_angle(const ClothMesh& m, VertexId v) {
  const core::Mesh& mesh = m.mesh();
  for (core::HalfedgeId g : CGAL::halfedges_around_target(v, mesh))
    if (!mesh.is_border(g)) {
      const VertexId a = mesh.target(mesh.next(g)), b = mesh.source(g);
      const auto u = [&](VertexId w) { return Eigen::Vector2d(m.u(w).x(), m.u(w).y()); };
      const auto M = (m.sizing(v) + m.sizing(a) + m.sizing(b)) / 3;
      return std::acos(metric_max_cosine(u(v), u(a), u(b), M, {true, false, false})) * 180 / M_PI;
    }
  return 180.0;
}

// Two triangles: a corner c = (0, 0) with a = (0.25, 0), b = (0, 0.25), and the far apex Y on
// the diagonal, where (a, Y, b) is equilateral in `metric` (3:1 at 45°).
ClothMesh corner_pair(const MetricField& metric) {
  const Eigen::Matrix2d M = metric({0, 0});
  const Eigen::Vector2d a(0.25, 0), b(0, 0.25), diagonal(1, 1);
  const double ab = std::sqrt((a - b).dot(M * (a - b)));
  double lo = 0.13, hi = 2;  // Y = t (1, 1) with |a - Y|_M = |a - b|_M, by bisection
  for (int k = 0; k < 100; ++k) {
    const double t = 0.5 * (lo + hi);
    const Eigen::Vector2d d = t * diagonal - a;
    (std::sqrt(d.dot(M * d)) < ab ? lo : hi) = t;
  }
  core::TriangleSoup s;
  s.u = {{0, 0}, a, b, lo * diagonal};
  for (const auto& u : s.u) s.x.emplace_back(u.x(), u.y(), 0);
  s.tris = {{0, 1, 2}, {1, 3, 2}};
  ClothMesh m = core::build_cloth_mesh(s);
  apply_metric(m, metric);
  return m;
}

}  // namespace

TEST(ImprovePasses, CornerSplitsGiveASmallAngledCornerTriangleASecondTriangle) {
  // Two triangles: a corner c = (0, 0) with a = (0.25, 0), b = (0, 0.25), and the far apex Y on
  // the diagonal, where (a, Y, b) is equilateral in a 3:1 metric at 45°. The corner measures
  // about 143° in that metric (cos = (1 - 9) / (1 + 9)), so its triangle's other angles are
  // 18.4°, and no move of a or b along the boundary helps. Splitting a-b and smoothing the new
  // vertex toward Y lifts them: the split is kept, and the smallest angle rises by far.
  const MetricField metric = anisotropic_metric(1.2, 0.4, 45);
  ClothMesh m = corner_pair(metric);
  const core::InvariantReference ref = core::make_reference(m);
  const VertexId c(0);
  ASSERT_TRUE(forced_corner(m.mesh(), c));
  EXPECT_NEAR(corner_angle(m, c), 18.43, 0.01);
  RemeshParams p;
  MeshOperations ops(m, p, AttributeTransfer{metric});
  ops.guard_flip_sizes(true);
  ImproveStats st;
  split_forced_corners(ops, p.improve, p.improve.smooth_below_deg, no_flips, st);
  EXPECT_EQ(st.corner_splits, 1);
  EXPECT_GT(st.relocations, 0) << "the new vertex was smoothed";
  EXPECT_EQ(m.mesh().number_of_faces(), 4u);
  EXPECT_FALSE(forced_corner(m.mesh(), c)) << "the corner has two triangles";
  const auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  EXPECT_LE(measure_quality(m).edge_size.max, 1.0);
  const double worst = measure_quality(m).metric_min_angle_unforced_deg;
  std::cout << "smallest unforced metric angle 18.4° -> " << worst << "°\n";
  EXPECT_GT(worst, 25.0);
}

TEST(ImprovePasses, CornerSplitsThatSmoothingCannotImproveAreNotKept) {
  // A 4 x 4 sheet (every edge <= 1 in the metric) under a 3:1 metric at 135°: two one-triangle
  // corners measure about 143°, their triangles' other angles 18.4°. Here the far apex is the
  // mirror image of the corner, the split vertex sits at the best place already, and nothing
  // improves: the splits are tried and dropped, the mesh is unchanged. At 45° the one-triangle
  // corners measure 37° and nothing is tried.
  for (const double deg : {45.0, 135.0}) {
    core::SheetSpec spec;
    spec.nx = spec.ny = 4;
    spec.pattern = core::DiagonalPattern::Uniform;
    ClothMesh m = core::build_cloth_mesh(core::make_sheet(spec));
    const MetricField metric = anisotropic_metric(1.2, 0.4, deg);
    apply_metric(m, metric);
    RemeshParams p;
    int small = 0;
    for (VertexId v : m.mesh().vertices())
      small += forced_corner(m.mesh(), v) && corner_angle(m, v) < p.improve.corner_split_below_deg;
    EXPECT_EQ(small, deg == 45.0 ? 0 : 2) << deg << "°";
    const ClothMesh before = m;
    MeshOperations ops(m, p, AttributeTransfer{metric});
    ops.guard_flip_sizes(true);
    ImproveStats st;
    split_forced_corners(ops, p.improve, p.improve.smooth_below_deg, no_flips, st);
    EXPECT_EQ(st.corner_splits, 0) << deg << "°";
    EXPECT_EQ(st.relocations, 0) << deg << "°";
    ASSERT_EQ(m.mesh().number_of_vertices(), before.mesh().number_of_vertices());
    for (VertexId v : m.mesh().vertices()) EXPECT_EQ(m.u(v), before.u(v)) << "vertex " << v.idx();
  }
}

TEST(ImprovePasses, CornerSplitsOffAtZeroOrWithoutSmoothing) {
  // The two-triangle corner that a split fixes (above), with corner_split_below_deg 0 or
  // smooth_sweeps 0: nothing is split.
  const MetricField metric = anisotropic_metric(1.2, 0.4, 45);
  for (int variant = 0; variant < 2; ++variant) {
    ClothMesh m = corner_pair(metric);
    RemeshParams p;
    if (variant == 0)
      p.improve.corner_split_below_deg = 0;
    else
      p.improve.smooth_sweeps = 0;
    MeshOperations ops(m, p, AttributeTransfer{metric});
    ops.guard_flip_sizes(true);
    ImproveStats st;
    split_forced_corners(ops, p.improve, p.improve.smooth_below_deg, no_flips, st);
    EXPECT_EQ(st.corner_splits, 0) << "variant " << variant;
    EXPECT_EQ(m.mesh().number_of_faces(), 2u) << "variant " << variant;
  }
}

namespace {

// A jittered uniform sheet (seeded) under a constant metric: irregular, every edge <= 1.
ClothMesh jittered_sheet(std::mt19937_64& rng, int n, double jitter, const MetricField& metric) {
  core::SheetSpec spec;
  spec.nx = spec.ny = n;
  spec.pattern = core::DiagonalPattern::Uniform;
  ClothMesh m = core::build_cloth_mesh(core::make_sheet(spec));
  std::uniform_real_distribution<double> d(-jitter / n, jitter / n);
  for (VertexId v : m.mesh().vertices())
    if (!m.mesh().is_border(m.mesh().halfedge(v))) {
      const double x = m.u(v).x() + d(rng), y = m.u(v).y() + d(rng);
      m.u(v) = core::Point2(x, y);
      m.x(v) = core::Point3(x, y, 0);
    }
  apply_metric(m, metric);
  return m;
}

}  // namespace

TEST(ImprovePasses, CollapseMinAngleIsTheSmallestAngleAroundTheSurvivorAfterTheCollapse) {
  const std::uint64_t seed = test::test_seed(16002);
  std::cout << "seed " << seed << " (LOOM_SEED)\n";
  std::mt19937_64 rng(seed);
  ClothMesh m = jittered_sheet(rng, 6, 0.3, anisotropic_metric(0.8, 0.4, 30));
  RemeshParams p;
  p.collapse_hysteresis = 0;
  int checked = 0, refused = 0;
  for (core::HalfedgeId h : m.mesh().halfedges()) {
    MeshOperations ops(m, p);
    const double predicted = collapse_min_angle(ops, h);
    if (ops.can_collapse(h) != OpStatus::Done) {
      EXPECT_EQ(predicted, -std::numeric_limits<double>::infinity());
      ++refused;
      continue;
    }
    ClothMesh c = m;  // same indices
    MeshOperations cops(c, p);
    const CollapseResult r = cops.collapse(h);
    ASSERT_EQ(r.status, OpStatus::Done);
    // The faces that had the removed vertex, but the two on the edge (same indices in c).
    std::vector<core::FaceId> changed;
    for (core::HalfedgeId g : CGAL::halfedges_around_target(m.mesh().source(h), m.mesh()))
      if (!m.mesh().is_border(g) && m.mesh().face(g) != m.mesh().face(h) &&
          m.mesh().face(g) != m.mesh().face(m.mesh().opposite(h)))
        changed.push_back(m.mesh().face(g));
    double worst = -1;
    for (core::FaceId f : changed) {
      ASSERT_FALSE(c.mesh().is_removed(f));
      const auto vs = c.face_vertices(f);
      const auto u = [&](VertexId w) { return Eigen::Vector2d(c.u(w).x(), c.u(w).y()); };
      const auto M = (c.sizing(vs[0]) + c.sizing(vs[1]) + c.sizing(vs[2])) / 3;
      // Forced corners as before the collapse (collapse_min_angle's definition).
      const std::array<bool, 3> skip = {forced_corner(m.mesh(), vs[0]), forced_corner(m.mesh(), vs[1]),
                                        forced_corner(m.mesh(), vs[2])};
      worst = std::max(worst, metric_max_cosine(u(vs[0]), u(vs[1]), u(vs[2]), M, skip));
    }
    EXPECT_NEAR(predicted, std::acos(worst), 1e-12) << "halfedge " << h.idx();
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(refused, 0);
}

TEST(ImprovePasses, WorstCollapsesRemoveSliversAndKeepTheEdgeBound) {
  // Interior vertices pushed most of the way toward a neighbour leave slivers far below
  // collapse_below_deg; the worst-element collapses remove them, keep the invariants and every
  // edge <= 1, and raise the smallest angle. With collapse_below_deg 0 nothing changes.
  const std::uint64_t seed = test::test_seed(16003);
  std::cout << "seed " << seed << " (LOOM_SEED)\n";
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 5; ++trial) {
    const MetricField metric = anisotropic_metric(0.5, 0.5, 0);
    ClothMesh m = jittered_sheet(rng, 6, 0.1, metric);
    core::Mesh& mesh = m.mesh();
    std::vector<VertexId> interior;
    for (VertexId v : mesh.vertices())
      if (!mesh.is_border(mesh.halfedge(v))) interior.push_back(v);
    std::uniform_int_distribution<std::size_t> pick(0, interior.size() - 1);
    for (int moved = 0, attempts = 0; moved < 2 && attempts < 100; ++attempts) {
      const VertexId v = interior[pick(rng)];
      const VertexId w = mesh.source(mesh.halfedge(v));
      const core::Point2 u_old = m.u(v);
      const Eigen::Vector2d uv(u_old.x(), u_old.y()), uw(m.u(w).x(), m.u(w).y());
      const Eigen::Vector2d to = uv + 0.85 * (uw - uv);
      m.u(v) = core::Point2(to.x(), to.y());
      if (!core::check_invariants(m).ok()) {  // the star would fold: another vertex
        m.u(v) = u_old;
        continue;
      }
      m.x(v) = core::Point3(to.x(), to.y(), 0);
      ++moved;
    }
    ASSERT_TRUE(core::check_invariants(m).ok()) << "trial " << trial << ": the start is valid";
    ASSERT_LE(measure_quality(m).edge_size.max, 1.0) << "trial " << trial << ": the start keeps the bound";
    const double before = measure_quality(m).metric.min_angle_deg.min;
    ASSERT_LT(before, 15.0) << "trial " << trial;
    RemeshParams p;
    p.collapse_hysteresis = 0;
    ClothMesh off = m;
    {
      RemeshParams q = p;
      q.improve.collapse_below_deg = 0;
      MeshOperations ops(off, q, AttributeTransfer{metric});
      ImproveStats st;
      collapse_worst(ops, q.improve, [](MeshOperations&, std::vector<core::FaceId>, long&) { return 0L; }, st);
      EXPECT_EQ(st.worst_collapses, 0);
      EXPECT_EQ(off.mesh().number_of_faces(), m.mesh().number_of_faces());
    }
    const core::InvariantReference ref = core::make_reference(m);
    MeshOperations ops(m, p, AttributeTransfer{metric});
    ImproveStats st;
    collapse_worst(ops, p.improve, [](MeshOperations&, std::vector<core::FaceId>, long&) { return 0L; }, st);
    EXPECT_GE(st.worst_collapses, 1) << "trial " << trial;
    const auto rep = core::check_invariants(m, &ref);
    EXPECT_TRUE(rep.ok()) << "trial " << trial << ": " << core::format_violations(rep.violations);
    EXPECT_LE(measure_quality(m).edge_size.max, 1.0) << "trial " << trial;
    EXPECT_GT(measure_quality(m).metric.min_angle_deg.min, before + 5) << "trial " << trial;
  }
}
