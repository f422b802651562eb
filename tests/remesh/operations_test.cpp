// The operations layer: split, flip (sign convention), collapse rules, attribute transfer.
#include <gtest/gtest.h>

#include <CGAL/boost/graph/Euler_operations.h>

#include <algorithm>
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
