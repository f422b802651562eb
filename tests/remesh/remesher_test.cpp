// The remesher (METHOD.md §3) against the done-when targets, its reproducibility, and
// the quality metrics (METHOD.md §8).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::remesh;
using core::ClothMesh;

namespace {

ClothMesh unit_square(int n = 2) {
  core::SheetSpec s;
  s.nx = s.ny = n;
  return core::build_cloth_mesh(core::make_sheet(s));
}

std::set<std::array<double, 4>> edge_set(const ClothMesh& m) {
  std::set<std::array<double, 4>> out;
  for (core::EdgeId e : m.mesh().edges()) {
    auto a = m.u(m.mesh().vertex(e, 0)), b = m.u(m.mesh().vertex(e, 1));
    std::array<double, 4> k{a.x(), a.y(), b.x(), b.y()};
    if (std::make_pair(b.x(), b.y()) < std::make_pair(a.x(), a.y())) k = {b.x(), b.y(), a.x(), a.y()};
    out.insert(k);
  }
  return out;
}

std::string obj_text(const ClothMesh& m) {
  std::ostringstream os;
  os.precision(17);
  core::write_obj(m, os);
  return os.str();
}

struct Target {
  const char* name;
  const char* spec;
};

}  // namespace

class StaticRemesh : public ::testing::TestWithParam<Target> {};

// Done when: every edge size <= 1, >= 80% in [0.5, 1], metric p5 min angle >= 30°, none < 15°,
// remeshing again changes <= 2% of the edges; and the invariants hold.
TEST_P(StaticRemesh, MeetsTheQualityTargets) {
  const Target t = GetParam();
  ClothMesh m = unit_square();
  auto ref = core::make_reference(m);
  MetricField metric = parse_size_spec(t.spec);
  RemeshStats st = remesh_static(m, RemeshParams{}, metric);
  EXPECT_TRUE(st.split_converged);
  EXPECT_TRUE(st.collapse_converged);
  EXPECT_GT(st.splits, 100);
  auto rep = core::check_invariants(m, &ref);
  ASSERT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  QualityReport q = measure_quality(m);
  std::cout << t.name << ": " << quality_to_json(q).dump() << "\n";
  EXPECT_LE(q.edge_size.max, 1.0);
  EXPECT_EQ(q.edge_size.share_le_1, 1.0);
  EXPECT_GE(q.edge_size.share_in_half_one, 0.8);
  EXPECT_GE(q.metric.min_angle_deg.p5, 30.0);
  EXPECT_GE(q.metric.min_angle_deg.min, 15.0);

  // Remeshing again: with the quality passes, at most 2% of the edges see a split, flip or
  // collapse and at most 3% of the vertices move (the passes' gain threshold); without them
  // (the plain remesher), at most 2% of the edges differ at all.
  ClothMesh again = m;
  RemeshStats st2 = remesh_static(again, RemeshParams{}, metric);
  std::cout << "  re-remesh: " << st2.operations() << " operations, " << st2.relocations << " relocations\n";
  EXPECT_LE(static_cast<double>(st2.operations()), 0.02 * static_cast<double>(q.edges));
  EXPECT_LE(static_cast<double>(st2.relocations), 0.03 * static_cast<double>(q.vertices));
  RemeshParams plain;
  plain.improve.smooth_sweeps = plain.improve.swap_sweeps = plain.improve.collapse_sweeps = 0;
  ClothMesh p1 = unit_square();
  remesh_static(p1, plain, metric);
  ClothMesh p2 = p1;
  RemeshStats st3 = remesh_static(p2, plain, metric);
  auto a = edge_set(p1), b = edge_set(p2);
  std::vector<std::array<double, 4>> diff;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(diff));
  std::cout << "  plain re-remesh: " << st3.operations() << " operations, " << diff.size() << " of " << a.size()
            << " edges changed\n";
  EXPECT_LE(static_cast<double>(diff.size()), 0.02 * static_cast<double>(a.size()));
}

INSTANTIATE_TEST_SUITE_P(Targets, StaticRemesh,
                         ::testing::Values(Target{"uniform", "0.05"}, Target{"aniso_5to1_30deg", "0.1,0.02,30"},
                                           Target{"graded", "graded:0.02,0.1"}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Remesher, BitForBitReproducible) {
  ClothMesh a = unit_square(3), b = unit_square(3);
  MetricField metric = parse_size_spec("0.08,0.03,20");
  RemeshStats sa = remesh_static(a, RemeshParams{}, metric), sb = remesh_static(b, RemeshParams{}, metric);
  EXPECT_EQ(sa.splits, sb.splits);
  EXPECT_EQ(sa.flips, sb.flips);
  EXPECT_EQ(sa.collapses, sb.collapses);
  EXPECT_GT(sa.flips, 0);
  EXPECT_EQ(obj_text(a), obj_text(b));
}

TEST(Remesher, CoarsensAFineMeshByCollapses) {
  ClothMesh m = unit_square(20);
  auto ref = core::make_reference(m);
  RemeshStats st = remesh_static(m, RemeshParams{}, uniform_metric(0.2));
  EXPECT_GT(st.collapses, 100);
  EXPECT_LT(m.num_faces(), 800u / 4);
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  EXPECT_LE(measure_quality(m).edge_size.max, 1.0);
}

TEST(Remesher, DynamicSizingRefinesWhereTheSheetBends) {
  // A sheet bent into a half-cylinder along u_x: the curvature criterion refines across.
  core::SheetSpec s;
  s.nx = s.ny = 4;
  core::TriangleSoup soup = core::make_sheet(s);
  const double r = 1 / M_PI;
  for (std::size_t i = 0; i < soup.u.size(); ++i) {
    double phi = soup.u[i].x() / r;
    soup.x[i] = {r * std::sin(phi), soup.u[i].y(), r * std::cos(phi)};
  }
  ClothMesh m = core::build_cloth_mesh(soup);
  auto ref = core::make_reference(m);
  RemeshParams p;
  p.sizing.criteria.curvature_normals = false;  // one estimate keeps the test small
  RemeshStats st = remesh::remesh(m, p);
  EXPECT_TRUE(st.split_converged);
  EXPECT_GT(st.splits, 10);
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  // Edges along u_x (across the bend) became shorter than along u_y.
  double lx = 0, ly = 0;
  for (core::EdgeId e : m.mesh().edges()) {
    auto a = m.u(m.mesh().vertex(e, 0)), b = m.u(m.mesh().vertex(e, 1));
    if (a.y() == b.y()) lx = std::max(lx, std::abs(a.x() - b.x()));
    if (a.x() == b.x()) ly = std::max(ly, std::abs(a.y() - b.y()));
  }
  EXPECT_LT(lx, ly);
  EXPECT_LE(measure_quality(m).edge_size.max, 1.0);  // the postcondition (remesher.hpp)
}

namespace {

// The smallest principal stretch of face f (world against material).
double min_principal_stretch(const ClothMesh& m, core::FaceId f) {
  const auto vs = m.face_vertices(f);
  Eigen::Matrix<double, 3, 2> Dx;
  Eigen::Matrix2d Du;
  for (int c = 0; c < 2; ++c) {
    const auto a = m.x(vs[c + 1]), b = m.x(vs[0]);
    Dx.col(c) = Eigen::Vector3d(a.x() - b.x(), a.y() - b.y(), a.z() - b.z());
    Du.col(c) = Eigen::Vector2d(m.u(vs[c + 1]).x() - m.u(vs[0]).x(), m.u(vs[c + 1]).y() - m.u(vs[0]).y());
  }
  const Eigen::Matrix<double, 3, 2> F = Dx * Du.inverse();
  return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(F.transpose() * F).eigenvalues()[0]));
}

// A jittered sheet folded isometrically by 150° along the mesh line u_x = 0.5 (a fold far
// sharper than size_min resolves): every face is unstretched before remeshing.
ClothMesh folded_sheet(std::uint64_t seed, int n) {
  core::SheetSpec s;
  s.nx = s.ny = n;
  core::TriangleSoup soup = core::make_sheet(s);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-0.24 / n, 0.24 / n);
  const double a = 150 * M_PI / 180;
  for (std::size_t i = 0; i < soup.u.size(); ++i) {
    Eigen::Vector2d& u = soup.u[i];
    const bool inside = u.x() > 0 && u.x() < 1 && u.y() > 0 && u.y() < 1;
    if (inside) u.y() += U(rng);
    if (inside && u.x() != 0.5) u.x() += U(rng);
    const double d = u.x() - 0.5;
    soup.x[i] = d <= 0 ? Eigen::Vector3d(u.x(), u.y(), 0) : Eigen::Vector3d(0.5 + d * std::cos(a), u.y(), d * std::sin(a));
  }
  return core::build_cloth_mesh(soup);
}

double min_stretch_after_remesh(ClothMesh m, double size_min, double flip_bound, double collapse_bound,
                                bool passes, RemeshStats* st_out) {
  auto ref = core::make_reference(m);
  RemeshParams p;
  p.sizing.size_min = size_min;
  p.sizing.size_max = 0.5;
  p.flip_max_world_deviation = flip_bound;
  p.collapse_max_world_deviation = collapse_bound;
  // With the quality passes, relocation's own bound (improve.max_world_deviation) applies too;
  // it is left at its default whatever the operations' bounds are.
  p.improve.dynamic = passes;
  RemeshStats st = remesh::remesh(m, p);
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
  double lowest = 1e300;
  for (core::FaceId f : m.mesh().faces()) lowest = std::min(lowest, min_principal_stretch(m, f));
  if (st_out) *st_out = st;
  return lowest;
}

}  // namespace

// Remeshing does not cut across a fold the sizing field cannot resolve: with the world-deviation
// bounds no face ends up compressed, while without them the faces that straddle the fold are
// (to about sin 15° = 0.26 of their material length across it). Sheets of 12-20 cells coarsened
// to a finest size of 0.1 and 0.2, so that collapses (and flips) near the fold are wanted;
// with and without the quality passes.
TEST(Remesher, FlipsAndCollapsesDoNotCutAcrossAnUnresolvedFold) {
  const std::uint64_t seed = test::test_seed(16103);
  std::cout << "seed " << seed << " (LOOM_SEED)\n";
  const double inf = std::numeric_limits<double>::infinity();
  long refused_flips = 0, refused_collapses = 0;
  double free_lowest = 1;
  for (int n : {12, 16, 20})
    for (double size_min : {0.1, 0.2})
      for (bool passes : {false, true}) {
        RemeshStats st;
        const double guarded = min_stretch_after_remesh(folded_sheet(seed, n), size_min, 0.05, 0.1, passes, &st);
        // With the passes, relocations compress the faces next to this fold a little: each move
        // within improve.max_strain_change of its star's range, but that range can already hold
        // a face that a flip of the passes compressed (flips are bounded by their world gap,
        // not by strain). Seeds 1-5 reach 0.849-0.95 (0.26 with no bounds at all).
        const double floor = passes ? 0.8 : 0.999;
        EXPECT_GT(guarded, floor) << "seed " << seed << ", " << n << " cells, size_min " << size_min
                                  << (passes ? ", quality passes on" : "");
        refused_flips += st.world_refused_flips;
        refused_collapses += st.world_refused_collapses;
        free_lowest =
            std::min(free_lowest, min_stretch_after_remesh(folded_sheet(seed, n), size_min, inf, inf, passes, &st));
        EXPECT_EQ(st.world_refused_flips + st.world_refused_collapses, 0);
      }
  std::cout << "refused " << refused_flips << " flips, " << refused_collapses << " collapses; without the bounds the "
            << "smallest principal stretch is " << free_lowest << "\n";
  EXPECT_GT(refused_collapses, 0) << "seed " << seed;
  EXPECT_LT(free_lowest, 0.9) << "seed " << seed << ": without the bounds, remeshing cuts across the fold";
}

// The remesher's postcondition (remesher.hpp): after every remesh, EVERY edge has size <= 1 in
// the metric. Over uniform, anisotropic (5:1 and 10:1 at several angles) and graded fields, from
// a coarse, a medium and a fine start (refinement- and collapse-driven), with and without vertex
// relaxation, and remeshing an adapted mesh to the next field (collapse-loop flips).
namespace {

const char* const kPostconditionSpecs[] = {
    "0.05",           "0.2,0.02,0",      "0.2,0.02,30",     "0.2,0.02,45",       "0.2,0.02,60",
    "0.2,0.02,90",    "0.1,0.01,30",     "0.08,0.03,20",    "0.1,0.02,-15",      "graded:0.02,0.1",
    "graded:0.01,0.2", "graded:0.03,0.15,0.2,0.6",
};

void expect_every_edge_at_most_one(const ClothMesh& m, const std::string& what) {
  QualityReport q = measure_quality(m);
  EXPECT_LE(q.edge_size.max, 1.0) << what;
  EXPECT_EQ(q.edge_size.share_le_1, 1.0) << what;
}

}  // namespace

TEST(RemesherPostcondition, EveryEdgeAtMostOneForStaticFields) {
  for (const char* spec : kPostconditionSpecs) {
    MetricField metric = parse_size_spec(spec);
    for (int n : {2, 7, 24}) {
      for (bool improve : {false, true}) {
        ClothMesh m = unit_square(n);
        auto ref = core::make_reference(m);
        RemeshParams p;
        if (!improve) p.improve.smooth_sweeps = p.improve.swap_sweeps = p.improve.collapse_sweeps = 0;
        const std::string what = std::string(spec) + " from " + std::to_string(n) + "x" + std::to_string(n) +
                                 (improve ? " with quality passes" : " plain");
        RemeshStats st;
        ASSERT_NO_THROW(st = remesh_static(m, p, metric)) << what;
        EXPECT_EQ(st.invalid_edges_left, 0) << what;
        expect_every_edge_at_most_one(m, what);
        auto rep = core::check_invariants(m, &ref);
        ASSERT_TRUE(rep.ok()) << what << ": " << core::format_violations(rep.violations);
      }
    }
  }
}

// Fields whose tensors change fast across a few edges (as dynamic sizing does near a fold or an
// obstacle): a size step, a steep ramp, and anisotropy whose direction turns across the sheet.
TEST(RemesherPostcondition, EveryEdgeAtMostOneForFieldsThatChangeFast) {
  const std::pair<const char*, MetricField> fields[] = {
      {"step 0.01 | 0.2", [](const Eigen::Vector2d& u) { return uniform_metric(u.x() < 0.5 ? 0.01 : 0.2)(u); }},
      {"steep ramp", parse_size_spec("graded:0.01,0.2,0.45,0.55")},
      {"turning 10:1", [](const Eigen::Vector2d& u) { return anisotropic_metric(0.2, 0.02, 180 * u.x())(u); }},
      {"checkerboard 5:1 at 0/90", [](const Eigen::Vector2d& u) {
         const int c = static_cast<int>(std::floor(4 * u.x()) + std::floor(4 * u.y()));
         return anisotropic_metric(0.1, 0.02, c % 2 ? 90 : 0)(u);
       }},
      {"checkerboard 10:1 at 30/120, sizes differ", [](const Eigen::Vector2d& u) {
         const int c = static_cast<int>(std::floor(5 * u.x()) + std::floor(5 * u.y()));
         return c % 2 ? anisotropic_metric(0.2, 0.02, 30)(u) : anisotropic_metric(0.05, 0.01, 120)(u);
       }},
  };
  for (const auto& [name, metric] : fields)
    for (int n : {2, 24}) {
      ClothMesh m = unit_square(n);
      auto ref = core::make_reference(m);
      const std::string what = std::string(name) + " from " + std::to_string(n) + "x" + std::to_string(n);
      ASSERT_NO_THROW(remesh_static(m, RemeshParams{}, metric)) << what;
      expect_every_edge_at_most_one(m, what);
      auto rep = core::check_invariants(m, &ref);
      ASSERT_TRUE(rep.ok()) << what << ": " << core::format_violations(rep.violations);
    }
}

// The split loop's redirect (RemeshParams::split_redirect_size): a field whose
// tensors on the boundary lines y = 1 and x = 1 differ from those just inside (5:1 at 0° there,
// at 90° inside). A boundary edge is valid by its own endpoints' tensors, but any triangle on it
// has an edge to its apex that crosses the jump and is invalid; splitting only that edge moves
// the apex toward the boundary forever. Splitting the boundary edge first converges.
TEST(RemesherSplitRedirect, ConvergesWhereTheTensorsJumpAtTheBoundary) {
  const MetricField metric = [](const Eigen::Vector2d& u) {
    return anisotropic_metric(0.1, 0.02, u.x() == 1 || u.y() == 1 ? 0 : 90)(u);
  };
  {
    ClothMesh m = unit_square(2);
    RemeshParams off;
    off.split_redirect_size = 1e30;
    EXPECT_THROW(remesh_static(m, off, metric), RemeshError);  // the loop without the redirect
  }
  ClothMesh m = unit_square(2);
  auto ref = core::make_reference(m);
  RemeshStats st;
  ASSERT_NO_THROW(st = remesh_static(m, RemeshParams{}, metric));
  EXPECT_GT(st.split_redirects, 0);
  EXPECT_LT(st.split_rounds, RemeshParams{}.split_rounds_max / 2);
  expect_every_edge_at_most_one(m, "boundary jump");
  auto rep = core::check_invariants(m, &ref);
  ASSERT_TRUE(rep.ok()) << core::format_violations(rep.violations);
}

TEST(RemesherSplitRedirect, NeverActsOnAConstantField) {
  // Both sizes of an edge agree on a constant field: a longer edge is invalid itself.
  for (const char* spec : {"0.05", "0.2,0.02,0", "0.2,0.02,30", "0.1,0.01,30", "0.1,0.02,-15"})
    for (int n : {2, 7, 24}) {
      ClothMesh m = unit_square(n);
      RemeshStats st = remesh_static(m, RemeshParams{}, parse_size_spec(spec));
      EXPECT_EQ(st.split_redirects, 0) << spec << " from " << n << "x" << n;
    }
}

TEST(RemesherPostcondition, EveryEdgeAtMostOneWhenAnAdaptedMeshFollowsTheNextField) {
  // Each remesh starts from the mesh adapted to the previous field, so the collapse loop (and
  // its local flips) does much of the work, as in a dynamic run.
  ClothMesh m = unit_square(2);
  auto ref = core::make_reference(m);
  long collapses = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (const char* spec : kPostconditionSpecs) {
      RemeshStats st = remesh_static(m, RemeshParams{}, parse_size_spec(spec));
      collapses += st.collapses;
      expect_every_edge_at_most_one(m, std::string("then ") + spec);
      auto rep = core::check_invariants(m, &ref);
      ASSERT_TRUE(rep.ok()) << spec << ": " << core::format_violations(rep.violations);
    }
  EXPECT_GT(collapses, 1000);
}

TEST(RemesherPostcondition, EveryEdgeAtMostOneInDynamicRemeshing) {
  // A travelling wave across the sheet, remeshed every "frame" with the dynamic sizing field
  // (curvature and velocity criteria): regions refine as the crest arrives and coarsen after it.
  ClothMesh m = unit_square(4);
  auto ref = core::make_reference(m);
  RemeshParams p;
  p.sizing.size_min = 0.01;
  long collapses = 0, splits = 0;
  for (int frame = 0; frame < 16; ++frame) {
    const double phase = 0.7 * frame, amplitude = 0.05;
    for (core::VertexId v : m.mesh().vertices()) {
      const double ux = m.u(v).x(), uy = m.u(v).y();
      const double arg = 2 * M_PI * (3 * ux + 1 * uy) - phase;
      m.x(v) = core::Point3(ux, uy, amplitude * std::sin(arg));
      m.x0(v) = m.x(v);
      m.velocity(v) = core::Vector3(0, 0, -amplitude * std::cos(arg) * 0.5 / 0.04);
    }
    RemeshStats st;
    ASSERT_NO_THROW(st = remesh::remesh(m, p)) << "frame " << frame;
    splits += st.splits;
    collapses += st.collapses;
    expect_every_edge_at_most_one(m, "frame " + std::to_string(frame));
    auto rep = core::check_invariants(m, &ref);
    ASSERT_TRUE(rep.ok()) << "frame " << frame << ": " << core::format_violations(rep.violations);
  }
  EXPECT_GT(splits, 100);
  EXPECT_GT(collapses, 100);
}

TEST(Quality, RightTrianglesAndJsonNames) {
  ClothMesh m = unit_square(2);
  apply_metric(m, uniform_metric(1.0));
  QualityReport q = measure_quality(m);
  EXPECT_EQ(q.triangles, 8u);
  EXPECT_EQ(q.edges, 16u);
  EXPECT_NEAR(q.material.min_angle_deg.min, 45, 1e-9);
  EXPECT_NEAR(q.material.aspect.p50, 12 * std::sqrt(3.0) * 0.125 / std::pow(1 + std::sqrt(0.5), 2), 1e-9);
  EXPECT_NEAR(q.edge_size.max, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(q.edge_size.share_in_half_one, 1.0, 1e-12);
  core::json j = quality_to_json(q);
  for (const char* space : {"material", "world", "metric"})
    for (const char* what : {"min_angle_deg", "aspect"})
      for (const char* k : {"min", "p1", "p5", "p50"}) EXPECT_TRUE(j[space][what].contains(k)) << space << what << k;
  for (const char* k : {"share_le_1", "share_in_half_one", "share_in_sqrt2", "max"})
    EXPECT_TRUE(j["metric"]["edge_size"].contains(k)) << k;
  // Stretch the world by 2 along x: world angles change, material ones do not.
  for (auto v : m.mesh().vertices()) m.x(v) = core::Point3(2 * m.x(v).x(), m.x(v).y(), 0);
  QualityReport w = measure_quality(m);
  EXPECT_NEAR(w.material.min_angle_deg.min, 45, 1e-9);
  EXPECT_LT(w.world.min_angle_deg.min, 40);
}

TEST(Quality, PercentilesNearestRank) {
  std::vector<double> v;
  for (int i = 100; i >= 0; --i) v.push_back(i);
  Percentiles p = percentiles(v);
  EXPECT_EQ(p.min, 0);
  EXPECT_EQ(p.p1, 1);
  EXPECT_EQ(p.p5, 5);
  EXPECT_EQ(p.p50, 50);
}

TEST(Remesher, QualityPassesRaiseTheWorstMetricAnglesAndKeepTheTargets) {
  // The quality passes (remesh.improve, on by default) against the plain remesher, at 5:1, 30°
  // and 0°: same faces, better angles, all edges still valid.
  for (const char* spec : {"0.1,0.02,30", "0.1,0.02,0"}) {
    MetricField metric = parse_size_spec(spec);
    ClothMesh plain = unit_square(), relaxed = unit_square();
    auto ref = core::make_reference(relaxed);
    RemeshParams p;
    p.improve.smooth_sweeps = p.improve.swap_sweeps = p.improve.collapse_sweeps = 0;
    remesh_static(plain, p, metric);
    p.improve = ImproveParams{};
    RemeshStats st = remesh_static(relaxed, p, metric);
    EXPECT_GT(st.relocations, 100) << spec;
    auto rep = core::check_invariants(relaxed, &ref);
    ASSERT_TRUE(rep.ok()) << core::format_violations(rep.violations);
    QualityReport a = measure_quality(plain), b = measure_quality(relaxed);
    std::cout << spec << ": metric p5 min angle " << a.metric.min_angle_deg.p5 << " -> " << b.metric.min_angle_deg.p5
              << ", min " << a.metric.min_angle_deg.min << " -> " << b.metric.min_angle_deg.min << "\n";
    EXPECT_GT(b.metric.min_angle_deg.p5, a.metric.min_angle_deg.p5 + 3) << spec;
    EXPECT_GE(b.metric.min_angle_deg.min, a.metric.min_angle_deg.min - 1e-9) << spec;
    EXPECT_LE(b.edge_size.max, 1.0);
    EXPECT_GE(b.edge_size.share_in_half_one, 0.8);
  }
}
