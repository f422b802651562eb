// Remeshing across seams (issue 14): a split of a sewn edge splits its partner at the same world
// point and sews the four halves; a seam vertex is never removed or moved; collapses next to a
// seam keep it sewn; the static remesher refines a seamed tube on both sides of its seams alike.
// Every step runs the invariant checker (its seam checks included); seeds are printed.
#include <gtest/gtest.h>

#include <CGAL/boost/graph/iterator.h>

#include <random>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/format.hpp"
#include "loom/core/invariants.hpp"
#include "loom/remesh/fuzz.hpp"
#include "loom/remesh/operations.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"
#include "loom/remesh/sizing_field.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::remesh;
using core::ClothMesh;
using core::EdgeId;
using core::HalfedgeId;
using core::VertexId;

namespace {

ClothMesh tube(long faces) { return core::build_cloth_mesh(fuzz_mesh("seamed", faces)); }

int sewn_count(const ClothMesh& m) {
  int n = 0;
  for (HalfedgeId h : m.mesh().halfedges()) n += m.seam(h);
  return n;
}

HalfedgeId some_sewn(const ClothMesh& m, int skip = 0) {
  for (HalfedgeId h : m.mesh().halfedges())
    if (m.seam(h) && skip-- == 0) return h;
  return HalfedgeId();
}

void expect_valid(const ClothMesh& m, const std::string& what) {
  const core::InvariantReport r = core::check_invariants(m);
  EXPECT_TRUE(r.ok()) << what << "\n" << core::format_violations(r.violations);
}

RemeshParams loose_params() {
  RemeshParams p;
  p.sizing.aspect_min = 0.05;
  return p;
}

}  // namespace

TEST(SeamOps, SplittingASewnEdgeSplitsItsPartner) {
  ClothMesh m = tube(300);
  const core::Mesh& mesh = m.mesh();
  for (VertexId v : mesh.vertices()) m.sizing(v) = core::SizingTensor::Identity() * 100.0;
  MeshOperations ops(m, loose_params());
  const int before = sewn_count(m);
  const HalfedgeId h = some_sewn(m, 3), p = m.seam_partner(h);
  ASSERT_NE(p, HalfedgeId());
  const core::Point2 ua = m.u(mesh.source(h)), ub = m.u(mesh.target(h));
  const core::Point2 pa = m.u(mesh.source(p)), pb = m.u(mesh.target(p));
  const SplitResult r = ops.split(mesh.edge(h));
  ASSERT_EQ(r.status, OpStatus::Done);
  ASSERT_NE(r.partner, VertexId());
  EXPECT_EQ(m.x(r.vertex), m.x(r.partner)) << "one world point, bit for bit";
  EXPECT_EQ(m.x0(r.vertex), m.x0(r.partner));
  EXPECT_GE(m.node(r.vertex), 0);
  EXPECT_EQ(m.node(r.vertex), m.node(r.partner));
  EXPECT_EQ(m.node_vertices(m.node(r.vertex)).size(), 2u) << "a fresh node";
  EXPECT_EQ(m.u(r.vertex), CGAL::midpoint(ua, ub)) << "each side at its own material midpoint";
  EXPECT_EQ(m.u(r.partner), CGAL::midpoint(pa, pb));
  EXPECT_EQ(sewn_count(m), before + 2) << "each side's edge became two sewn halves";
  for (VertexId w : {r.vertex, r.partner})
    for (HalfedgeId g : CGAL::halfedges_around_source(w, mesh))
      if (mesh.is_border(mesh.opposite(g))) {
        EXPECT_TRUE(m.seam(g));
        EXPECT_NE(m.seam_partner(g), HalfedgeId());
      }
  expect_valid(m, "after the seam split");
}

TEST(SeamOps, SeamVerticesLeaveOnlyAlongTheSeamNeverMoveAndSeamsNeverFlip) {
  ClothMesh m = tube(300);
  const core::Mesh& mesh = m.mesh();
  for (VertexId v : mesh.vertices()) m.sizing(v) = core::SizingTensor::Identity();
  MeshOperations ops(m, loose_params());
  const HalfedgeId h = some_sewn(m, 2);
  const VertexId s = mesh.source(h);
  // every collapse that would take s into its panel (off the seam)
  for (HalfedgeId g : CGAL::halfedges_around_source(s, mesh))
    if (!mesh.is_border(mesh.edge(g))) {
      EXPECT_EQ(ops.collapse(g).status, OpStatus::Seam) << "halfedge " << g.idx();
    }
  EXPECT_EQ(ops.relocate(s, Eigen::Vector2d(m.u(s).x(), m.u(s).y() + 1e-3)), OpStatus::Seam);
  EXPECT_EQ(ops.flip(mesh.edge(h)), OpStatus::BoundaryEdge);
  EXPECT_STREQ(to_string(OpStatus::Seam), "seam");
  expect_valid(m, "after the refusals");
}

// A collapse along a seam takes the partner vertex with it, into the partner of the survivor.
TEST(SeamOps, CollapsingAlongASeamCollapsesBothSides) {
  ClothMesh m = tube(300);
  const core::Mesh& mesh = m.mesh();
  for (VertexId v : mesh.vertices()) m.sizing(v) = core::SizingTensor::Identity() * 0.01;  // everything short
  MeshOperations ops(m, loose_params());
  const int before = sewn_count(m);
  const std::size_t vertices = m.num_vertices();
  // a sewn halfedge whose source is inside the seam (not its end on the tube's rim)
  HalfedgeId h;
  for (HalfedgeId g : mesh.halfedges())
    if (m.seam(g) && m.u(mesh.source(g)).y() > 0.3 && m.u(mesh.source(g)).y() < 0.7) h = g;
  ASSERT_NE(h, HalfedgeId());
  const int n0 = m.node(mesh.source(h)), n1 = m.node(mesh.target(h));
  const core::Point3 x1 = m.x(mesh.target(h));
  const CollapseResult r = ops.collapse(h);
  ASSERT_EQ(r.status, OpStatus::Done);
  ASSERT_NE(r.partner, VertexId());
  EXPECT_EQ(m.num_vertices(), vertices - 2) << "one vertex on each side";
  EXPECT_TRUE(m.node_vertices(n0).empty()) << "the removed node is gone";
  EXPECT_EQ(m.node(r.survivor), n1);
  EXPECT_EQ(m.node(r.partner), n1);
  EXPECT_EQ(m.x(r.survivor), x1);
  EXPECT_EQ(m.x(r.partner), x1);
  EXPECT_EQ(sewn_count(m), before - 2) << "each side lost one sewn edge";
  expect_valid(m, "after the seam collapse");
}

// Random splits, flips, collapses and relocations restricted to the band of faces next to the
// seams, with the whole-mesh check after each performed one.
TEST(SeamOps, OperationsNextToTheSeamsKeepThemSewn) {
  const std::uint64_t seed = test::test_seed(14);
  std::cout << "seed " << seed << "\n";
  ClothMesh m = tube(600);
  const core::Mesh& mesh = m.mesh();
  for (VertexId v : mesh.vertices()) m.sizing(v) = core::SizingTensor::Identity() * 50.0;
  MeshOperations ops(m, loose_params());
  std::mt19937_64 rng(seed);
  int performed[4] = {0, 0, 0, 0}, seam_splits = 0, seam_collapses = 0;
  for (int op = 0; op < 600; ++op) {
    // an edge with an end next to a seam vertex
    std::vector<EdgeId> near;
    for (EdgeId e : mesh.edges()) {
      bool touches = false;
      for (int k = 0; k < 2 && !touches; ++k)
        for (HalfedgeId g : CGAL::halfedges_around_target(mesh.vertex(e, k), mesh)) touches |= m.node(mesh.source(g)) >= 0;
      if (touches) near.push_back(e);
    }
    ASSERT_FALSE(near.empty());
    const EdgeId e = near[rng() % near.size()];
    const int kind = static_cast<int>(rng() % 4);
    bool done = false;
    if (kind == 0) {
      const SplitResult r = ops.split(e);
      done = r.status == OpStatus::Done;
      seam_splits += r.partner != VertexId();
    }
    if (kind == 1) done = ops.flip(e) == OpStatus::Done;
    if (kind == 2) {
      const CollapseResult r = ops.collapse(mesh.halfedge(e, rng() % 2));
      done = r.status == OpStatus::Done;
      seam_collapses += r.partner != VertexId();
    }
    if (kind == 3) {
      const VertexId v = mesh.vertex(e, rng() % 2);
      const core::Point2 c = m.u(v);
      done = ops.relocate(v, Eigen::Vector2d(c.x() + 1e-3 * (double(rng() % 2001) / 1000 - 1), c.y())) == OpStatus::Done;
    }
    if (!done) continue;
    ++performed[kind];
    const core::InvariantReport r = core::check_invariants(m);
    ASSERT_TRUE(r.ok()) << "seed " << seed << " op " << op << " kind " << kind << "\n" << core::format_violations(r.violations);
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(performed[k], 0) << "kind " << k << " never performed";
  EXPECT_GT(seam_splits, 0);
  EXPECT_GT(seam_collapses, 0);
}

// A static remesh to a uniform size finer than the tube: both sides of each seam end with the
// same vertices along it (every seam split is a pair), every edge along the seams is at most 1
// in the metric, and the seams stay sewn.
TEST(SeamOps, TheStaticRemesherRefinesAcrossASeamAsOnEitherSide) {
  ClothMesh m = tube(300);
  const int before = sewn_count(m);
  const double h = 0.02;
  remesh_static(m, RemeshParams{}, uniform_metric(h));
  m.collect_garbage();
  expect_valid(m, "after remesh_static");
  const core::Mesh& mesh = m.mesh();
  EXPECT_GT(sewn_count(m), 2 * before);
  int sewn = 0;
  for (HalfedgeId g : mesh.halfedges()) {
    if (!m.seam(g)) continue;
    ++sewn;
    const double len = std::sqrt(CGAL::squared_distance(m.u(mesh.source(g)), m.u(mesh.target(g))));
    EXPECT_LE(len, h * (1 + 1e-9)) << "a seam edge longer than the size";
  }
  EXPECT_EQ(sewn % 2, 0);
}

// Two unit squares sewn along the world edge x = 1, panel B's material frame turned 90°: a size
// fine across the seam in panel A (fine along world x) reaches B's seam vertices as fine along
// B's v (world x in B's frame), and the field is the same world size on both sides.
TEST(SeamOps, TheSizingFieldIsContinuousAcrossASeamInEachPanelsFrame) {
  core::TriangleSoup s;
  s.x = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}};
  s.u = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {10, 0}, {10, 1}, {9, 1}, {9, 0}};  // B: (-y, x - 1) + (10, 0)
  s.node = {0, 1, 2, 3, 1, 5, 6, 2};
  s.tris = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  ClothMesh m = core::build_cloth_mesh(s);
  ASSERT_EQ(sewn_count(m), 2);
  core::SizingTensor fine_x;
  fine_x << 100, 0, 0, 1;
  for (core::FaceId f : m.mesh().faces()) m.face_sizing(f) = m.u(m.face_vertices(f)[0]).x() < 5 ? fine_x : core::SizingTensor::Zero();
  compute_vertex_sizing(m);
  core::SizingTensor fine_v;
  fine_v << 1, 0, 0, 100;
  for (VertexId v : m.mesh().vertices()) {
    if (m.node(v) < 0) continue;
    const bool in_b = m.u(v).x() > 5;
    EXPECT_LT((m.sizing(v) - (in_b ? fine_v : fine_x)).norm(), 1e-9)
        << (in_b ? "B" : "A") << " seam vertex " << v.idx() << ":\n" << m.sizing(v);
  }
  // Off the seam B keeps its own (zero) field.
  for (VertexId v : m.mesh().vertices())
    if (m.node(v) < 0 && m.u(v).x() > 5) {
      EXPECT_EQ(m.sizing(v), core::SizingTensor::Zero());
    }
}
