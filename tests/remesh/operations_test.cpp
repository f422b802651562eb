// The operations layer: split, flip (sign convention), collapse rules, attribute transfer.
#include <gtest/gtest.h>

#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/iterator.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/operations.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::remesh;
using core::ClothMesh;
using core::HalfedgeId;
using core::Mesh;
using core::VertexId;

namespace {

ClothMesh sheet(int n, core::DiagonalPattern p = core::DiagonalPattern::Alternating) {
  core::SheetSpec s;
  s.nx = s.ny = n;
  s.pattern = p;
  return core::build_cloth_mesh(core::make_sheet(s));
}

VertexId vertex_at(const ClothMesh& m, double x, double y) {
  for (VertexId v : m.mesh().vertices())
    if (m.u(v).x() == x && m.u(v).y() == y) return v;
  ADD_FAILURE() << "no vertex at " << x << ", " << y;
  return VertexId();
}

void set_sizing(ClothMesh& m, const core::SizingTensor& M) {
  for (VertexId v : m.mesh().vertices()) m.sizing(v) = M;
}

// Two triangles (i, j, k) and (j, i, l) sharing edge i-j; `reverse` adds them in the other
// order so that the edge's first halfedge points the other way.
ClothMesh pair(Eigen::Vector2d k, Eigen::Vector2d l, bool reverse) {
  core::TriangleSoup s;
  s.u = {{0, 0}, {2, 0}, k, l};
  for (auto& u : s.u) s.x.emplace_back(u.x(), u.y(), 0);
  s.tris = {{0, 1, 2}, {1, 0, 3}};
  if (reverse) std::swap(s.tris[0], s.tris[1]);
  return core::build_cloth_mesh(s);
}

core::EdgeId shared_edge(const ClothMesh& m) {
  for (core::EdgeId e : m.mesh().edges())
    if (!m.mesh().is_border(e)) return e;
  return core::EdgeId();
}

Eigen::Vector3d ev3(const core::Point3& p) { return {p.x(), p.y(), p.z()}; }

Eigen::Vector3d total_momentum(const ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (core::FaceId f : m.faces())
    for (VertexId v : cm.face_vertices(f)) {
      auto vel = cm.velocity(v);
      p += cm.material_area(f) / 3 * Eigen::Vector3d(vel.x(), vel.y(), vel.z());
    }
  return p;
}

}  // namespace

TEST(Split, InteriorEdgeSplitsBothFacesAndAveragesAttributes) {
  ClothMesh m = sheet(2);
  auto ref = core::make_reference(m);
  VertexId a = vertex_at(m, 0.5, 0.5), b = vertex_at(m, 1.0, 0.5);
  m.velocity(a) = core::Vector3(1, 2, 3);
  m.velocity(b) = core::Vector3(3, 0, -1);
  m.x(b) = core::Point3(1.0, 0.5, 0.2);
  m.sizing(a) = core::SizingTensor::Identity();
  m.sizing(b) = 3 * core::SizingTensor::Identity();
  HalfedgeId h = m.mesh().halfedge(a, b);
  ASSERT_NE(h, Mesh::null_halfedge());
  const auto V = m.num_vertices(), E = m.num_edges(), F = m.num_faces();
  MeshOperations ops(m, RemeshParams{});
  SplitResult r = ops.split(m.mesh().edge(h));
  ASSERT_EQ(r.status, OpStatus::Done);
  EXPECT_EQ(m.num_vertices(), V + 1);
  EXPECT_EQ(m.num_edges(), E + 3);
  EXPECT_EQ(m.num_faces(), F + 2);
  EXPECT_EQ(m.u(r.vertex), core::Point2(0.75, 0.5));
  EXPECT_EQ(m.x(r.vertex), core::Point3(0.75, 0.5, 0.1));
  EXPECT_EQ(m.velocity(r.vertex), core::Vector3(2, 1, 1));
  EXPECT_TRUE(m.sizing(r.vertex).isApprox(2 * core::SizingTensor::Identity()));
  EXPECT_FALSE(m.pinned(r.vertex));
  EXPECT_EQ(m.mesh().degree(r.vertex), 4u);
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
}

TEST(Split, BoundaryEdgeSplitsItsOneFace) {
  ClothMesh m = sheet(2);
  auto ref = core::make_reference(m);
  HalfedgeId h = m.mesh().halfedge(vertex_at(m, 0, 0), vertex_at(m, 0.5, 0));
  const auto V = m.num_vertices(), E = m.num_edges(), F = m.num_faces();
  AttributeTransfer t;
  t.metric = uniform_metric(0.25);
  MeshOperations ops(m, RemeshParams{}, t);
  SplitResult r = ops.split(m.mesh().edge(h));
  ASSERT_EQ(r.status, OpStatus::Done);
  EXPECT_EQ(m.num_vertices(), V + 1);
  EXPECT_EQ(m.num_edges(), E + 2);
  EXPECT_EQ(m.num_faces(), F + 1);
  EXPECT_EQ(m.mesh().degree(r.vertex), 3u);
  EXPECT_TRUE(m.sizing(r.vertex).isApprox(16 * core::SizingTensor::Identity()));  // metric at u
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
}

// METHOD.md §3 sign convention: a skinny pair flips, a Delaunay pair does not, whichever way
// the edge's first halfedge points.
TEST(Flip, DelaunayTestSignConventionForBothEdgeOrientations) {
  int orientations_seen[2] = {0, 0};
  for (bool reverse : {false, true}) {
    ClothMesh skinny = pair({1, 0.1}, {1, -0.1}, reverse);
    ClothMesh fat = pair({1, 1.5}, {1, -1.5}, reverse);
    for (ClothMesh* m : {&skinny, &fat}) set_sizing(*m, core::SizingTensor::Identity());
    core::EdgeId es = shared_edge(skinny), ef = shared_edge(fat);
    orientations_seen[skinny.mesh().source(skinny.mesh().halfedge(es)).idx() == 0]++;
    MeshOperations ops_s(skinny, RemeshParams{}), ops_f(fat, RemeshParams{});
    EXPECT_TRUE(ops_s.should_flip(es)) << "reverse " << reverse;
    EXPECT_FALSE(ops_f.should_flip(ef)) << "reverse " << reverse;
    EXPECT_EQ(ops_s.flip(es), OpStatus::Done);
    EXPECT_FALSE(ops_s.should_flip(es)) << "the flipped pair is Delaunay";
    auto rep = core::check_invariants(skinny);
    EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
    // The new diagonal joins k and l.
    EXPECT_NE(skinny.mesh().halfedge(VertexId(2), VertexId(3)), Mesh::null_halfedge());
  }
  EXPECT_EQ(orientations_seen[0], 1);
  EXPECT_EQ(orientations_seen[1], 1);
}

TEST(Flip, UsesTheAveragedMetric) {
  // Euclidean-skinny, but squeezing u_x by 20 makes the pair Delaunay in the metric.
  ClothMesh m = pair({1, 0.1}, {1, -0.1}, false);
  core::SizingTensor M = Eigen::Vector2d(0.05 * 0.05, 1).asDiagonal();
  set_sizing(m, M);
  MeshOperations ops(m, RemeshParams{});
  EXPECT_FALSE(ops.should_flip(shared_edge(m)));
  set_sizing(m, core::SizingTensor::Identity());
  EXPECT_TRUE(ops.should_flip(shared_edge(m)));
}

TEST(Flip, HysteresisKeepsACocircularPair) {
  // A square: the opposite angles sum to exactly π; with ε > 0 it never flips.
  ClothMesh m = pair({1, 1}, {1, -1}, false);
  set_sizing(m, core::SizingTensor::Identity());
  MeshOperations ops(m, RemeshParams{});
  EXPECT_FALSE(ops.should_flip(shared_edge(m)));
  RemeshParams p;
  p.edge_flip_threshold = -0.01;  // negative ε would flip it: the threshold is what decides
  MeshOperations ops2(m, p);
  EXPECT_TRUE(ops2.should_flip(shared_edge(m)));
}

TEST(Flip, RefusesBoundaryDuplicateAndInverted) {
  ClothMesh m = sheet(2);
  MeshOperations ops(m, RemeshParams{});
  HalfedgeId b = m.mesh().halfedge(vertex_at(m, 0, 0), vertex_at(m, 0.5, 0));
  EXPECT_EQ(ops.flip(m.mesh().edge(b)), OpStatus::BoundaryEdge);
  EXPECT_FALSE(ops.should_flip(m.mesh().edge(b)));
  // Non-convex quad: flipping would invert a triangle.
  ClothMesh dart = pair({1, 0.2}, {-1, -0.1}, false);
  EXPECT_EQ(MeshOperations(dart, RemeshParams{}).flip(shared_edge(dart)), OpStatus::Inverted);
  // A valence-3 vertex: flipping one of its edges would duplicate an existing edge.
  core::TriangleSoup s;
  s.u = {{0, 0}, {1, 0}, {0, 1}, {0.3, 0.3}};
  for (auto& u : s.u) s.x.emplace_back(u.x(), u.y(), 0);
  s.tris = {{0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
  ClothMesh fan = core::build_cloth_mesh(s);
  HalfedgeId h = fan.mesh().halfedge(VertexId(0), VertexId(3));
  const auto E = fan.num_edges();
  EXPECT_EQ(MeshOperations(fan, RemeshParams{}).flip(fan.mesh().edge(h)), OpStatus::DuplicateEdge);
  EXPECT_EQ(fan.num_edges(), E);
  EXPECT_TRUE(core::check_invariants(fan).ok());
}

namespace {

// The square (0,0), (2,0), k = (1,1), l = (1,-1) folded isometrically across i-j by `fold_deg`:
// k and l lifted to (1, ±cos a, sin a).
ClothMesh folded_square(double fold_deg) {
  const double a = fold_deg * M_PI / 180;
  core::TriangleSoup s;
  s.u = {{0, 0}, {2, 0}, {1, 1}, {1, -1}};
  s.x = {{0, 0, 0}, {2, 0, 0}, {1, std::cos(a), std::sin(a)}, {1, -std::cos(a), std::sin(a)}};
  s.tris = {{0, 1, 2}, {1, 0, 3}};
  return core::build_cloth_mesh(s);
}

// A 5x5 sheet with its interior vertices jittered in u by up to 0.04.
ClothMesh jittered_sheet5(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  ClothMesh m = sheet(5);
  for (VertexId v : m.mesh().vertices())
    if (!m.mesh().is_border(v, true)) m.u(v) = core::Point2(m.u(v).x() + 0.04 * U(rng), m.u(v).y() + 0.04 * U(rng));
  return m;
}

// The world point of the piecewise-linear surface of triangle (a, b, c) at material point u.
Eigen::Vector3d surface_at(const ClothMesh& m, std::array<VertexId, 3> t, const Eigen::Vector2d& u) {
  Eigen::Vector2d p[3];
  Eigen::Vector3d x[3];
  for (int c = 0; c < 3; ++c) {
    p[c] = {m.u(t[c]).x(), m.u(t[c]).y()};
    x[c] = {m.x(t[c]).x(), m.x(t[c]).y(), m.x(t[c]).z()};
  }
  Eigen::Matrix2d D;
  D << p[1] - p[0], p[2] - p[0];
  const Eigen::Vector2d b = D.inverse() * (u - p[0]);
  return x[0] + b[0] * (x[1] - x[0]) + b[1] * (x[2] - x[0]);
}

}  // namespace

TEST(Flip, WorldDeviationOfAnIsometricFoldIsItsHeightOverTheMeanSide) {
  for (double fold : {0.0, 10.0, 30.0, 60.0}) {
    ClothMesh m = folded_square(fold);
    MeshOperations ops(m, RemeshParams{});
    // The surfaces meet the crossing (1, 0) at (1, 0, 0) and (1, 0, sin a); every side is √2.
    EXPECT_NEAR(ops.flip_world_deviation(shared_edge(m)), std::sin(fold * M_PI / 180) / std::sqrt(2.0), 1e-15) << fold;
  }
}

// Property: for random convex quads with random world corners, the largest gap between the two
// surfaces over the quad is the one flip_world_deviation measures (at the diagonals' crossing);
// for a planar world quad (a rigid motion and scaling of u) it is 0.
TEST(Flip, WorldDeviationIsTheLargestGapOverTheQuad) {
  const std::uint64_t seed = loom::test::test_seed(16101);
  std::printf("seed %llu (LOOM_SEED)\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  int tested = 0;
  while (tested < 50) {
    const Eigen::Vector2d k(U(rng), 0.2 + std::abs(U(rng))), l(U(rng), -0.2 - std::abs(U(rng)));
    core::TriangleSoup s;
    s.u = {{-1, 0}, {1, 0}, {k.x(), k.y()}, {l.x(), l.y()}};
    // u_k and u_l on opposite sides of i-j; the quad must be convex, so k-l must cross i-j inside it.
    const double t = -l.y() / (k.y() - l.y()), cross = l.x() + t * (k.x() - l.x());
    if (!(std::abs(cross) < 0.9)) continue;
    for (int c = 0; c < 4; ++c) s.x.emplace_back(U(rng), U(rng), U(rng));
    s.tris = {{0, 1, 2}, {1, 0, 3}};
    ClothMesh m = core::build_cloth_mesh(s);
    const core::EdgeId e = shared_edge(m);
    MeshOperations ops(m, RemeshParams{});
    const std::array<VertexId, 3> old_a{VertexId(0), VertexId(1), VertexId(2)}, old_b{VertexId(1), VertexId(0), VertexId(3)};
    const std::array<VertexId, 3> new_a{VertexId(2), VertexId(3), VertexId(1)}, new_b{VertexId(3), VertexId(2), VertexId(0)};
    double side = 0;
    for (auto [a, b] : {std::pair{0, 2}, {2, 1}, {1, 3}, {3, 0}})
      side += (ev3(m.x(VertexId(a))) - ev3(m.x(VertexId(b)))).norm() / 4;
    // Sample the quad on a barycentric grid of each old triangle.
    double largest = 0;
    const int N = 40;
    for (int tri = 0; tri < 2; ++tri)
      for (int p = 0; p <= N; ++p)
        for (int q = 0; p + q <= N; ++q) {
          const auto& T = tri == 0 ? old_a : old_b;
          const Eigen::Vector2d u0(m.u(T[0]).x(), m.u(T[0]).y()), u1(m.u(T[1]).x(), m.u(T[1]).y()),
              u2(m.u(T[2]).x(), m.u(T[2]).y());
          const Eigen::Vector2d u = u0 + (double(p) / N) * (u1 - u0) + (double(q) / N) * (u2 - u0);
          // which new triangle holds u: the side of k-l
          const Eigen::Vector2d d = l - k, w = u - k, wj = Eigen::Vector2d(1, 0) - k;
          const bool in_a = (d.x() * w.y() - d.y() * w.x()) * (d.x() * wj.y() - d.y() * wj.x()) >= 0;  // j's side
          const Eigen::Vector3d gap = surface_at(m, T, u) - surface_at(m, in_a ? new_a : new_b, u);
          largest = std::max(largest, gap.norm());
        }
    const double measured = ops.flip_world_deviation(e);
    EXPECT_LE(largest, measured * side * (1 + 1e-9) + 1e-12) << "seed " << seed;
    EXPECT_GE(largest, 0.9 * measured * side) << "seed " << seed << " (the grid comes close to the crossing)";
    // The same quad mapped rigidly and scaled into space is planar: no deviation.
    const double sc = 0.5 + std::abs(U(rng));
    for (VertexId v : m.mesh().vertices())
      m.x(v) = core::Point3(sc * m.u(v).x() + 0.3, 0.2, sc * m.u(v).y() - 1);
    EXPECT_NEAR(ops.flip_world_deviation(e), 0.0, 1e-14) << "seed " << seed;
    ++tested;
  }
}

TEST(Flip, RefusesAFlipAcrossAFoldBeyondTheParameter) {
  ClothMesh m = folded_square(30);  // deviation sin 30° / √2 = 0.354
  const core::EdgeId e = shared_edge(m);
  MeshOperations ops(m, RemeshParams{});
  EXPECT_EQ(ops.can_flip(e), OpStatus::WorldDeviation);
  EXPECT_EQ(ops.world_refused_flips(), 0) << "a query is not an attempt";
  EXPECT_EQ(ops.flip(e), OpStatus::WorldDeviation);
  EXPECT_EQ(ops.world_refused_flips(), 1);
  EXPECT_EQ(m.mesh().halfedge(VertexId(2), VertexId(3)), Mesh::null_halfedge()) << "the mesh is unchanged";
  EXPECT_TRUE(core::check_invariants(m).ok());
  RemeshParams loose;
  loose.flip_max_world_deviation = 0.36;
  EXPECT_EQ(MeshOperations(m, loose).flip(e), OpStatus::Done);
  EXPECT_TRUE(core::check_invariants(m).ok());
  // A gentle bend (2°: 0.0123) flips under the default.
  ClothMesh g = folded_square(2);
  EXPECT_EQ(MeshOperations(g, RemeshParams{}).flip(shared_edge(g)), OpStatus::Done);
}

// A flip never turns a valid edge (size <= 1) into an invalid one (remesher.hpp postcondition):
// the new diagonal's size is edge_size(k, l), the same tensors before and after the flip.
TEST(Flip, RefusesANewDiagonalLongerThanOneFromAValidEdge) {
  // Skinny at k, so the Delaunay test wants the flip at any scale; |ij| = 2, |kl| = 3.1.
  struct Case {
    double scale;     // M = scale² I: sizes are scale × Euclidean lengths
    OpStatus expect;
  };
  for (Case c : {Case{0.45, OpStatus::EdgeTooLong},  // ij 0.9 -> kl 1.395: refused
                 Case{0.3, OpStatus::Done},          // ij 0.6 -> kl 0.93: valid to valid
                 Case{0.6, OpStatus::Done}}) {       // ij 1.2 -> kl 1.86: already invalid, may flip
    for (bool reverse : {false, true}) {
      ClothMesh m = pair({1, 0.1}, {1, -3}, reverse);
      set_sizing(m, c.scale * c.scale * core::SizingTensor::Identity());
      MeshOperations ops(m, RemeshParams{});
      EXPECT_FALSE(ops.flip_sizes_guarded());  // off until the remesher's split loop has converged
      EXPECT_EQ(ops.can_flip(shared_edge(m)), OpStatus::Done) << c.scale;
      ops.guard_flip_sizes(true);
      const core::EdgeId e = shared_edge(m);
      EXPECT_TRUE(ops.should_flip(e)) << c.scale;
      const double before = ops.edge_size(m.mesh().halfedge(e));
      const double diagonal = ops.edge_size(VertexId(2), VertexId(3));
      EXPECT_EQ(ops.can_flip(e), c.expect) << c.scale << " reverse " << reverse;
      EXPECT_EQ(ops.flip(e), c.expect) << c.scale << " reverse " << reverse;
      const HalfedgeId kl = m.mesh().halfedge(VertexId(2), VertexId(3));
      if (c.expect == OpStatus::Done) {
        ASSERT_NE(kl, Mesh::null_halfedge());
        EXPECT_EQ(ops.edge_size(kl), diagonal);  // the size the check used is the size after
      } else {
        EXPECT_EQ(kl, Mesh::null_halfedge());
        EXPECT_EQ(ops.edge_size(m.mesh().halfedge(shared_edge(m))), before);
      }
      EXPECT_TRUE(core::check_invariants(m).ok());
    }
  }
}

TEST(Collapse, InteriorCollapseKeepsTargetAttributes) {
  ClothMesh m = sheet(4);
  auto ref = core::make_reference(m);
  VertexId v0 = vertex_at(m, 0.5, 0.5), v1 = vertex_at(m, 0.5, 0.75);
  m.velocity(v1) = core::Vector3(0, 0, 7);
  HalfedgeId h = m.mesh().halfedge(v0, v1);
  ASSERT_NE(h, Mesh::null_halfedge());
  const auto V = m.num_vertices(), F = m.num_faces();
  MeshOperations ops(m, RemeshParams{});
  CollapseResult r = ops.collapse(h);
  ASSERT_EQ(r.status, OpStatus::Done);
  EXPECT_EQ(m.num_vertices(), V - 1);
  EXPECT_EQ(m.num_faces(), F - 2);
  EXPECT_EQ(m.u(r.survivor), core::Point2(0.5, 0.75));
  EXPECT_EQ(m.velocity(r.survivor), core::Vector3(0, 0, 7));
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
}

// A vertex lifted out of a flat star by z (a tent): the new star is flat, so the surfaces differ
// most at the removed vertex, by exactly z.
TEST(Collapse, WorldDeviationOfATentIsItsHeightOverTheMeanSpoke) {
  for (double z : {0.0, 0.01, 0.1}) {
    ClothMesh m = sheet(4);
    const VertexId v0 = vertex_at(m, 0.5, 0.5), v1 = vertex_at(m, 0.75, 0.5);
    m.x(v0) = core::Point3(0.5, 0.5, z);
    double spokes = 0;
    int n = 0;
    for (HalfedgeId g : CGAL::halfedges_around_target(v0, m.mesh())) {
      spokes += (ev3(m.x(m.mesh().source(g))) - ev3(m.x(v0))).norm();
      ++n;
    }
    MeshOperations ops(m, RemeshParams{});
    EXPECT_NEAR(ops.collapse_world_deviation(m.mesh().halfedge(v0, v1)), z / (spokes / n), 1e-15) << z;
  }
}

// Property: over random lifts of every legal collapse of a jittered sheet, no point of the star
// has a larger gap between the surfaces before and after than collapse_world_deviation says
// (its candidate points are complete), and an affine world map gives 0.
TEST(Collapse, WorldDeviationBoundsTheGapOverTheStar) {
  const std::uint64_t seed = loom::test::test_seed(16102);
  std::printf("seed %llu (LOOM_SEED)\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  ClothMesh m = jittered_sheet5(rng);
  MeshOperations ops(m, RemeshParams{});
  int checked = 0;
  for (HalfedgeId h : m.mesh().halfedges()) {
    if (ops.can_collapse(h) != OpStatus::Done) continue;
    const VertexId v0 = m.mesh().source(h), v1 = m.mesh().target(h);
    // Random world positions on the star, then the old and new surfaces sampled on each old face.
    for (VertexId v : m.mesh().vertices()) m.x(v) = core::Point3(m.u(v).x(), m.u(v).y(), 0.1 * U(rng));
    std::vector<std::array<VertexId, 3>> olds, news;
    double spokes = 0;
    int n = 0;
    for (HalfedgeId g : CGAL::halfedges_around_target(v0, m.mesh())) {
      spokes += (ev3(m.x(m.mesh().source(g))) - ev3(m.x(v0))).norm();
      ++n;
      if (m.mesh().is_border(g)) continue;
      auto vs = m.face_vertices(m.mesh().face(g));
      olds.push_back(vs);
      if (vs[0] == v1 || vs[1] == v1 || vs[2] == v1) continue;
      for (auto& a : vs)
        if (a == v0) a = v1;
      news.push_back(vs);
    }
    const double measured = ops.collapse_world_deviation(h) * (spokes / n);
    double largest = 0;
    const int N = 30;
    for (const auto& T : olds)
      for (int p = 0; p <= N; ++p)
        for (int q = 0; p + q <= N; ++q) {
          const Eigen::Vector2d u0(m.u(T[0]).x(), m.u(T[0]).y()), u1(m.u(T[1]).x(), m.u(T[1]).y()),
              u2(m.u(T[2]).x(), m.u(T[2]).y());
          const Eigen::Vector2d u = u0 + (double(p) / N) * (u1 - u0) + (double(q) / N) * (u2 - u0);
          // the new triangle holding u: the one whose smallest barycentric coordinate is largest
          double best = -1e300;
          Eigen::Vector3d at = Eigen::Vector3d::Zero();
          for (const auto& S : news) {
            Eigen::Vector2d a(m.u(S[0]).x(), m.u(S[0]).y()), b(m.u(S[1]).x(), m.u(S[1]).y()), c(m.u(S[2]).x(), m.u(S[2]).y());
            Eigen::Matrix2d D;
            D << b - a, c - a;
            const Eigen::Vector2d w = D.inverse() * (u - a);
            const double inside = std::min({1 - w[0] - w[1], w[0], w[1]});
            if (inside > best) {
              best = inside;
              at = surface_at(m, S, u);
            }
          }
          largest = std::max(largest, (surface_at(m, T, u) - at).norm());
        }
    EXPECT_LE(largest, measured * (1 + 1e-9) + 1e-12) << "seed " << seed << " halfedge " << h.idx();
    // An affine map of the star into space (a rotation of the plane, scaled) moves nothing.
    for (VertexId v : m.mesh().vertices())
      m.x(v) = core::Point3(0.6 * m.u(v).x() + 0.8 * m.u(v).y(), 0.3, -0.8 * m.u(v).x() + 0.6 * m.u(v).y());
    EXPECT_NEAR(ops.collapse_world_deviation(h), 0.0, 1e-13) << "seed " << seed << " halfedge " << h.idx();
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Collapse, RefusesACollapseAcrossAFoldBeyondTheParameter) {
  ClothMesh m = sheet(4);
  const VertexId v0 = vertex_at(m, 0.5, 0.5), v1 = vertex_at(m, 0.75, 0.5);
  const HalfedgeId h = m.mesh().halfedge(v0, v1);
  m.x(v0) = core::Point3(0.5, 0.5, 0.05);  // a tent of 0.05 over spokes of about 0.27: 0.18
  MeshOperations ops(m, RemeshParams{});
  const double d = ops.collapse_world_deviation(h);
  ASSERT_GT(d, 0.1);
  const auto V = m.num_vertices();
  EXPECT_EQ(ops.can_collapse(h), OpStatus::WorldDeviation);
  EXPECT_EQ(ops.collapse(h).status, OpStatus::WorldDeviation);
  EXPECT_EQ(ops.world_refused_collapses(), 1);
  EXPECT_EQ(ops.world_refused_flips(), 0);
  EXPECT_EQ(m.num_vertices(), V) << "the mesh is unchanged";
  RemeshParams loose;
  loose.collapse_max_world_deviation = d * 1.01;
  EXPECT_EQ(MeshOperations(m, loose).collapse(h).status, OpStatus::Done);
  EXPECT_TRUE(core::check_invariants(m).ok());
}

TEST(Collapse, RefusalsLeaveTheMeshUnchanged) {
  ClothMesh m = sheet(4);
  MeshOperations ops(m, RemeshParams{});
  const auto V = m.num_vertices();
  // Pinned vertex kept; the other direction is allowed.
  VertexId p = vertex_at(m, 0.5, 0.5), q = vertex_at(m, 0.75, 0.5);
  m.set_pinned(p, true);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(p, q)), OpStatus::Pinned);
  EXPECT_EQ(ops.collapse(m.mesh().halfedge(p, q)).status, OpStatus::Pinned);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(q, p)), OpStatus::Done);
  // A preserved vertex (a soft handle's) is kept the same way, and the collapse into it keeps
  // the flag on the survivor.
  m.set_pinned(p, false);
  m.set_preserved(p, true);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(p, q)), OpStatus::Pinned);
  EXPECT_EQ(ops.collapse(m.mesh().halfedge(p, q)).status, OpStatus::Pinned);
  EXPECT_TRUE(m.kept(p));
  m.set_preserved(p, false);
  m.set_pinned(p, true);
  // Boundary vertex along an interior edge.
  VertexId b = vertex_at(m, 0.5, 0.0), i = vertex_at(m, 0.5, 0.25);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(b, i)), OpStatus::BoundaryVertex);
  // Corner along a boundary edge; a straight-boundary vertex is allowed.
  VertexId c = vertex_at(m, 0.0, 0.0), n = vertex_at(m, 0.25, 0.0);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(c, n)), OpStatus::BoundaryCorner);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(n, c)), OpStatus::Done);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(b, n)), OpStatus::Done);
  // New edges too long in the metric.
  set_sizing(m, core::SizingTensor::Identity() * 1e4);
  EXPECT_EQ(ops.can_collapse(m.mesh().halfedge(q, p)), OpStatus::EdgeTooLong);
  EXPECT_EQ(m.num_vertices(), V);
  EXPECT_TRUE(core::check_invariants(m).ok());
}

// A corner of the reference stays, whatever its neighbours become. The bottom boundary
// a = (0, 0), v = (0.5, 0), c = (1, 2^-1074) turns at v by the smallest double, so v is a
// reference corner; the split of v-c rounds the midpoint to (0.75, 0), exactly collinear with a
// and v, and the collinearity test alone would then let v collapse into a.
TEST(Collapse, AReferenceCornerIsKeptWhenItsNeighboursBecomeCollinear) {
  core::TriangleSoup s;
  s.u = {{0, 0}, {0.5, 0}, {1, std::numeric_limits<double>::denorm_min()}, {0.5, 1}};
  for (auto& u : s.u) s.x.emplace_back(u.x(), u.y(), 0);
  s.tris = {{0, 1, 3}, {1, 2, 3}};
  ClothMesh m = core::build_cloth_mesh(s);
  const VertexId a = vertex_at(m, 0, 0), v = vertex_at(m, 0.5, 0), t = vertex_at(m, 0.5, 1);
  const VertexId c = vertex_at(m, 1, std::numeric_limits<double>::denorm_min());
  const core::InvariantReference ref = core::make_reference(m);
  ASSERT_EQ(std::count(ref.boundary_corners.begin(), ref.boundary_corners.end(), Eigen::Vector2d(0.5, 0)), 1);
  EXPECT_TRUE(m.preserved(v)) << "make_reference marks its corners";
  for (VertexId k : {a, c, t}) EXPECT_TRUE(m.preserved(k));

  MeshOperations ops(m, RemeshParams{});
  SplitResult sr = ops.split(m.mesh().edge(m.mesh().halfedge(v, c)));
  ASSERT_EQ(sr.status, OpStatus::Done);
  ASSERT_EQ(m.u(sr.vertex), core::Point2(0.75, 0));
  EXPECT_FALSE(m.preserved(sr.vertex));
  ASSERT_EQ(CGAL::orientation(m.u(a), m.u(v), m.u(sr.vertex)), CGAL::COLLINEAR);
  for (HalfedgeId h : {m.mesh().halfedge(v, a), m.mesh().halfedge(v, sr.vertex)}) {
    EXPECT_EQ(ops.can_collapse(h), OpStatus::Pinned);
    EXPECT_EQ(ops.collapse(h).status, OpStatus::Pinned);
  }
  // Without the flag, the operations' collinearity test would allow it.
  ClothMesh bare = m;
  bare.set_preserved(v, false);
  EXPECT_EQ(MeshOperations(bare, RemeshParams{}).can_collapse(bare.mesh().halfedge(v, a)), OpStatus::Done);
  auto rep = core::check_invariants(m, &ref);
  EXPECT_TRUE(rep.ok()) << core::format_violations(rep.violations);
}

TEST(Collapse, AspectFloorIsTheParameter) {
  ClothMesh m = sheet(4);
  VertexId q = vertex_at(m, 0.75, 0.5), p = vertex_at(m, 0.5, 0.5);
  HalfedgeId h = m.mesh().halfedge(q, p);
  RemeshParams strict;
  strict.sizing.aspect_min = 0.9;
  EXPECT_EQ(MeshOperations(m, strict).can_collapse(h), OpStatus::LowAspect);
  EXPECT_EQ(MeshOperations(m, RemeshParams{}).can_collapse(h), OpStatus::Done);
}

TEST(Collapse, ExactOrientationRefusesAnInvertingCollapse) {
  core::SheetSpec s;
  s.nx = s.ny = 2;
  s.pattern = core::DiagonalPattern::Uniform;
  core::TriangleSoup soup = core::make_sheet(s);
  soup.u[1] = {0.3, 0.2};  // pull (0.5, 0) inwards: collapsing the centre to (0,0) inverts a face
  soup.x[1] = {0.3, 0.2, 0};
  ClothMesh m = core::build_cloth_mesh(soup);
  VertexId c = vertex_at(m, 0.5, 0.5), o = vertex_at(m, 0, 0);
  HalfedgeId h = m.mesh().halfedge(c, o);
  ASSERT_NE(h, Mesh::null_halfedge());
  RemeshParams p;
  p.sizing.aspect_min = 1e-6;
  MeshOperations ops(m, p);
  EXPECT_EQ(ops.can_collapse(h), OpStatus::Inverted);
}

TEST(Collapse, LinkConditionRefusal) {
  // Random legal flips create configurations where two neighbours share a third neighbour
  // without a face: find one and check it is refused by the link condition.
  std::uint64_t seed = test::test_seed(7);
  std::cout << "seed " << seed << "\n";
  ClothMesh m = sheet(6);
  MeshOperations ops(m, RemeshParams{});
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, m.mesh().num_edges() - 1);
  for (int i = 0; i < 300; ++i) ops.flip(core::EdgeId(static_cast<Mesh::size_type>(pick(rng))));
  int found = 0;
  const auto V = m.num_vertices();
  for (HalfedgeId h : m.mesh().halfedges()) {
    if (ops.can_collapse(h) != OpStatus::LinkCondition) continue;
    EXPECT_FALSE(CGAL::Euler::does_satisfy_link_condition(m.mesh().edge(h), m.mesh()));
    EXPECT_EQ(ops.collapse(h).status, OpStatus::LinkCondition);
    ++found;
  }
  EXPECT_GT(found, 0);
  EXPECT_EQ(m.num_vertices(), V);
  EXPECT_TRUE(core::check_invariants(m).ok());
}

// collapse_sizes_ok is a necessary condition of a legal collapse (the remesher's collapse loop
// skips the full check where it fails): on a sheet with random anisotropic vertex tensors, every
// halfedge whose collapse is legal passes it, every one failing it is refused, and both cases
// occur. Collapses then go on under the invariant checker so the check also sees changed meshes.
TEST(Collapse, SizeConditionIsNecessaryForALegalCollapse) {
  const auto seed = loom::test::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  ClothMesh m = sheet(8);
  for (VertexId v : m.mesh().vertices()) {
    const double a = 2 + 60 * U(rng), b = 2 + 60 * U(rng), t = 3.14159 * U(rng);
    Eigen::Matrix2d R;
    R << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    m.sizing(v) = R * Eigen::Vector2d(a, b).asDiagonal() * R.transpose();
  }
  MeshOperations ops(m, RemeshParams{});
  int legal = 0, filtered = 0;
  for (int round = 0; round < 20; ++round) {
    std::vector<HalfedgeId> hs(m.mesh().halfedges().begin(), m.mesh().halfedges().end());
    HalfedgeId next;
    for (HalfedgeId h : hs) {
      const bool ok = ops.collapse_sizes_ok(h);
      const OpStatus st = ops.can_collapse(h);
      if (st == OpStatus::Done) {
        ++legal;
        ASSERT_TRUE(ok) << "round " << round << ": a legal collapse fails the size condition";
        if (next == HalfedgeId()) next = h;
      }
      if (!ok) {
        ++filtered;
        ASSERT_NE(st, OpStatus::Done) << "round " << round;
      }
    }
    if (next == HalfedgeId()) break;
    ASSERT_EQ(ops.collapse(next).status, OpStatus::Done);
    const auto rep = core::check_invariants(m);
    ASSERT_TRUE(rep.ok()) << "round " << round << ": " << core::format_violations(rep.violations);
  }
  EXPECT_GT(legal, 20);
  EXPECT_GT(filtered, 100);
}

TEST(Collapse, MomentumCorrectionConservesMomentum) {
  std::uint64_t seed = test::test_seed(11);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (bool conserve : {false, true}) {
    ClothMesh m = sheet(4);
    std::mt19937_64 r2 = rng;
    for (VertexId v : m.mesh().vertices()) m.velocity(v) = core::Vector3(d(r2), d(r2), d(r2));
    Eigen::Vector3d before = total_momentum(m);
    AttributeTransfer t;
    t.conserve_momentum = conserve;
    MeshOperations ops(m, RemeshParams{}, t);
    ASSERT_EQ(ops.collapse(m.mesh().halfedge(vertex_at(m, 0.5, 0.5), vertex_at(m, 0.75, 0.5))).status,
              OpStatus::Done);
    double change = (total_momentum(m) - before).norm();
    if (conserve)
      EXPECT_LT(change, 1e-12);
    else
      EXPECT_GT(change, 1e-4) << "guard: without the correction a collapse changes momentum";
  }
}

TEST(Operations, StatusNames) {
  EXPECT_STREQ(to_string(OpStatus::Done), "done");
  EXPECT_STREQ(to_string(OpStatus::LinkCondition), "link_condition");
  EXPECT_STREQ(to_string(OpStatus::EdgeTooLong), "edge_too_long");
}

TEST(Split, RefusedWhenTheRoundedMidpointWouldInvertATriangle) {
  // Search (seeded) for a nearly flat triangle (a, b, k) whose rounded edge midpoint lies on
  // the wrong side of k: the split must refuse instead of inverting a triangle.
  std::uint64_t seed = test::test_seed(13);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(0.1, 3.0), t(0.2, 0.8);
  bool found = false;
  for (int attempt = 0; attempt < 100000 && !found; ++attempt) {
    core::Point2 a(d(rng), d(rng)), b(d(rng), d(rng));
    double s = t(rng);
    core::Point2 k(a.x() + s * (b.x() - a.x()), a.y() + s * (b.y() - a.y()));
    for (int step = 0; step < 8 && CGAL::orientation(a, b, k) != CGAL::POSITIVE; ++step)
      k = core::Point2(k.x(), std::nextafter(k.y(), b.x() > a.x() ? 10.0 : -10.0));
    if (CGAL::orientation(a, b, k) != CGAL::POSITIVE) continue;
    core::Point2 w((a.x() + b.x()) / 2, (a.y() + b.y()) / 2);
    if (CGAL::orientation(a, w, k) == CGAL::POSITIVE && CGAL::orientation(w, b, k) == CGAL::POSITIVE) continue;
    found = true;
    core::TriangleSoup soup;
    soup.u = {{a.x(), a.y()}, {b.x(), b.y()}, {k.x(), k.y()}};
    for (auto& u : soup.u) soup.x.emplace_back(u.x(), u.y(), 0);
    soup.tris = {{0, 1, 2}};
    ClothMesh m = core::build_cloth_mesh(soup);
    MeshOperations ops(m, RemeshParams{});
    HalfedgeId h = m.mesh().halfedge(VertexId(0), VertexId(1));
    EXPECT_EQ(ops.split(m.mesh().edge(h)).status, OpStatus::Inverted);
    EXPECT_EQ(m.num_vertices(), 3u);
    EXPECT_TRUE(core::check_invariants(m).ok());
  }
  EXPECT_TRUE(found) << "no near-flat configuration found";
}

TEST(Relocate, MovesAnInteriorVertexAndInterpolates) {
  ClothMesh m = sheet(2);
  for (auto v : m.mesh().vertices()) {  // world = an affine map of u, so interpolation is exact
    m.x(v) = core::Point3(2 * m.u(v).x(), m.u(v).y(), 0.5 * m.u(v).x() + 0.25 * m.u(v).y());
    m.sizing(v) = core::SizingTensor::Identity();
  }
  VertexId c = vertex_at(m, 0.5, 0.5);
  m.u(c) = core::Point2(0.6, 0.55);  // off-centre: moving back to the centre improves angles
  m.x(c) = core::Point3(1.2, 0.55, 0.3 + 0.1375);
  MeshOperations ops(m, RemeshParams{});
  EXPECT_EQ(ops.relocate(c, {0.5, 0.5}), OpStatus::Done);
  EXPECT_EQ(m.u(c), core::Point2(0.5, 0.5));
  EXPECT_NEAR(m.x(c).x(), 1.0, 1e-12);
  EXPECT_NEAR(m.x(c).z(), 0.375, 1e-12);
  EXPECT_EQ(ops.relocate(c, {0.6, 0.55}), OpStatus::NoImprovement);  // worse again: refused
  EXPECT_EQ(ops.relocate(c, {1.2, 0.5}), OpStatus::Inverted);
  EXPECT_EQ(ops.relocate(vertex_at(m, 0.5, 0), {0.5, 0.1}), OpStatus::NoImprovement)
      << "a boundary vertex's target is projected onto its boundary segment: here its own place";
  m.set_pinned(c, true);
  EXPECT_EQ(ops.relocate(c, {0.51, 0.5}), OpStatus::Pinned);
  m.set_pinned(c, false);
  m.set_preserved(c, true);
  EXPECT_EQ(ops.relocate(c, {0.51, 0.5}), OpStatus::Pinned) << "preserved vertices are never moved";
  m.set_preserved(c, false);
  for (auto v : m.mesh().vertices()) m.sizing(v) = core::SizingTensor::Identity() * 4.5;  // h ≈ 0.47
  EXPECT_EQ(ops.relocate(c, {0.45, 0.5}), OpStatus::EdgeTooLong);
  EXPECT_TRUE(core::check_invariants(m).ok());
}

TEST(Relocate, MovesABoundaryVertexAlongItsSegmentOnly) {
  ClothMesh m = sheet(2);
  for (auto v : m.mesh().vertices()) {
    m.x(v) = core::Point3(2 * m.u(v).x(), m.u(v).y(), 0.5 * m.u(v).x() + 0.25 * m.u(v).y());
    m.sizing(v) = core::SizingTensor::Identity();
  }
  const core::InvariantReference ref = core::make_reference(m);
  VertexId b = vertex_at(m, 0.5, 0);
  m.u(b) = core::Point2(0.7, 0);  // off-centre along the bottom edge
  m.x(b) = core::Point3(1.4, 0, 0.35);
  MeshOperations ops(m, RemeshParams{});
  EXPECT_EQ(ops.relocate(b, {1.2, 0.3}), OpStatus::OutsideStar) << "projects beyond the segment's end";
  EXPECT_EQ(ops.relocate(b, {0.5, 0.05}), OpStatus::Done);
  EXPECT_EQ(m.u(b), core::Point2(0.5, 0)) << "projected onto the boundary, exactly on this axis-aligned one";
  EXPECT_NEAR(m.x(b).x(), 1.0, 1e-12);
  EXPECT_NEAR(m.x(b).z(), 0.25, 1e-12);
  EXPECT_TRUE(core::check_invariants(m, &ref).ok());
  VertexId corner = vertex_at(m, 0, 0);
  m.set_preserved(corner, false);
  EXPECT_EQ(ops.relocate(corner, {0.1, 0.0}), OpStatus::BoundaryCorner);
  m.set_pinned(b, true);
  EXPECT_EQ(ops.relocate(b, {0.6, 0}), OpStatus::Pinned);
  EXPECT_TRUE(core::check_invariants(m, &ref).ok());
}

// Property: for random moves of the interior vertices of a jittered sheet with random heights
// (the new world point on the old surface, as relocate() interpolates it), no point of the star
// has a larger gap between the world maps before and after than star_world_deviation says (its
// candidate points are complete) and the sampled gap comes close to it; an affine world map
// gives 0.
TEST(Relocate, WorldDeviationBoundsTheGapOverTheStar) {
  const std::uint64_t seed = loom::test::test_seed(16104);
  std::printf("seed %llu (LOOM_SEED)\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  ClothMesh m = jittered_sheet5(rng);
  MeshOperations ops(m, RemeshParams{});
  const auto uv = [&](VertexId a) { return Eigen::Vector2d(m.u(a).x(), m.u(a).y()); };
  // The star's triangle holding u (largest smallest barycentric weight) and the map there.
  const auto map_at = [&](const std::vector<std::array<VertexId, 3>>& tris, const Eigen::Vector2d& u, double* inside_out) {
    double best = -1e300;
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    for (const auto& S : tris) {
      Eigen::Matrix2d D;
      D << uv(S[1]) - uv(S[0]), uv(S[2]) - uv(S[0]);
      const Eigen::Vector2d w = D.inverse() * (u - uv(S[0]));
      const double inside = std::min({1 - w[0] - w[1], w[0], w[1]});
      if (inside > best) {
        best = inside;
        at = surface_at(m, S, u);
      }
    }
    if (inside_out) *inside_out = best;
    return at;
  };
  int checked = 0;
  double closest_ratio = 1;
  for (VertexId v : m.mesh().vertices()) {
    if (m.mesh().is_border(v, true)) continue;
    std::vector<std::array<VertexId, 3>> star;
    for (HalfedgeId g : CGAL::halfedges_around_target(v, m.mesh())) star.push_back(m.face_vertices(m.mesh().face(g)));
    for (int trial = 0; trial < 4; ++trial) {
      for (VertexId w : m.mesh().vertices()) m.x(w) = core::Point3(m.u(w).x(), m.u(w).y(), 0.1 * U(rng));
      const Eigen::Vector2d u_old = uv(v), u_new = u_old + 0.08 * Eigen::Vector2d(U(rng), U(rng));
      double inside = 0;
      const Eigen::Vector3d x_new = map_at(star, u_new, &inside);
      if (!(inside > 0.02)) continue;  // outside the star (or nearly): not a relocation
      const Eigen::Vector3d x_old = ev3(m.x(v));
      const double measured = ops.star_world_deviation(v, u_new, x_new);
      // The old map on a dense sampling of the old star, then the new one at the same points.
      std::vector<std::pair<Eigen::Vector2d, Eigen::Vector3d>> samples;
      const int N = 30;
      for (const auto& T : star)
        for (int p = 0; p <= N; ++p)
          for (int q = 0; p + q <= N; ++q) {
            const Eigen::Vector2d u = uv(T[0]) + (double(p) / N) * (uv(T[1]) - uv(T[0])) + (double(q) / N) * (uv(T[2]) - uv(T[0]));
            samples.emplace_back(u, surface_at(m, T, u));
          }
      m.u(v) = core::Point2(u_new.x(), u_new.y());
      m.x(v) = core::Point3(x_new.x(), x_new.y(), x_new.z());
      bool positive = true;
      for (const auto& T : star) {
        Eigen::Matrix2d D;
        D << uv(T[1]) - uv(T[0]), uv(T[2]) - uv(T[0]);
        positive = positive && D.determinant() > 0;
      }
      double largest = 0;
      for (const auto& [u, x] : samples) largest = std::max(largest, (map_at(star, u, nullptr) - x).norm());
      m.u(v) = core::Point2(u_old.x(), u_old.y());
      m.x(v) = core::Point3(x_old.x(), x_old.y(), x_old.z());
      if (!positive) continue;
      EXPECT_LE(largest, measured * (1 + 1e-9) + 1e-12) << "seed " << seed << " vertex " << v.idx();
      if (measured > 0) closest_ratio = std::min(closest_ratio, largest / measured);
      // An affine map of the star into space moves nothing, wherever the vertex goes in it.
      for (VertexId w : m.mesh().vertices())
        m.x(w) = core::Point3(0.6 * m.u(w).x() + 0.8 * m.u(w).y(), 0.3, -0.8 * m.u(w).x() + 0.6 * m.u(w).y());
      EXPECT_NEAR(ops.star_world_deviation(v, u_new, map_at(star, u_new, nullptr)), 0.0, 1e-13) << "seed " << seed;
      ++checked;
    }
  }
  std::printf("%d relocations checked; sampled gap / measured >= %.3f\n", checked, closest_ratio);
  EXPECT_GT(checked, 20);
  EXPECT_GT(closest_ratio, 0.8) << "seed " << seed << ": the sampling finds (nearly) the measured gap";
}
