// The invariant checker names every violation built on purpose, and reports valid meshes clean.
#include <gtest/gtest.h>

#include <CGAL/boost/graph/Euler_operations.h>

#include <cmath>
#include <set>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/sheet.hpp"

using namespace loom::core;

namespace {

bool has_kind(const InvariantReport& r, const std::string& kind) {
  for (const auto& v : r.violations)
    if (v.kind == kind) return true;
  return false;
}

ClothMesh sheet(int nx = 4, int ny = 3) {
  SheetSpec s;
  s.nx = nx;
  s.ny = ny;
  return build_cloth_mesh(make_sheet(s));
}

// Three faces around apex d over the open triangle a, b, c (a tetrahedron without its base).
ClothMesh open_tetrahedron(VertexId& a, VertexId& b, VertexId& c, VertexId& d) {
  ClothMesh m;
  a = m.add_vertex(Point2(0, 0), Point3(0, 0, 0));
  b = m.add_vertex(Point2(1, 0), Point3(1, 0, 0));
  c = m.add_vertex(Point2(0, 1), Point3(0, 1, 0));
  d = m.add_vertex(Point2(0.3, 0.3), Point3(0.3, 0.3, 1));
  EXPECT_NE(m.add_face(a, b, d), Mesh::null_face());
  EXPECT_NE(m.add_face(b, c, d), Mesh::null_face());
  EXPECT_NE(m.add_face(c, a, d), Mesh::null_face());
  return m;
}

}  // namespace

TEST(Invariants, CleanOnValidMeshesOfSeveralKinds) {
  // Plain sheet, sheet with two holes, single triangle, two components, open tetrahedron.
  std::vector<std::pair<std::string, ClothMesh>> meshes;
  meshes.emplace_back("sheet", sheet());
  SheetSpec holes;
  holes.nx = holes.ny = 10;
  holes.holes = {{Eigen::Vector2d(0.2, 0.2), Eigen::Vector2d(0.4, 0.4)},
                 {Eigen::Vector2d(0.6, 0.5), Eigen::Vector2d(0.8, 0.8)}};
  meshes.emplace_back("holes", build_cloth_mesh(make_sheet(holes)));
  {
    ClothMesh tri;
    auto a = tri.add_vertex(Point2(0, 0), Point3(0, 0, 0));
    auto b = tri.add_vertex(Point2(1, 0), Point3(1, 0, 0));
    auto c = tri.add_vertex(Point2(0, 1), Point3(0, 1, 0));
    tri.add_face(a, b, c);
    meshes.emplace_back("triangle", tri);
  }
  {
    TriangleSoup s1 = make_sheet(SheetSpec{});
    TriangleSoup s2 = s1;
    int off = static_cast<int>(s1.x.size());
    for (std::size_t i = 0; i < s2.x.size(); ++i) {
      s1.x.push_back(s2.x[i] + Eigen::Vector3d(2, 0, 0));
      s1.u.push_back(s2.u[i] + Eigen::Vector2d(2, 0));
    }
    for (auto t : s2.tris) s1.tris.push_back({t[0] + off, t[1] + off, t[2] + off});
    meshes.emplace_back("two components", build_cloth_mesh(s1));
  }
  VertexId a, b, c, d;
  meshes.emplace_back("open tetrahedron", open_tetrahedron(a, b, c, d));

  for (auto& [name, m] : meshes) {
    InvariantReference ref = make_reference(m);
    InvariantReport r = check_invariants(m, &ref);
    EXPECT_TRUE(r.ok()) << name << ":\n" << format_violations(r.violations);
  }
  EXPECT_EQ(check_invariants(meshes[1].second).boundary_loops, 3);
  EXPECT_EQ(check_invariants(meshes[1].second).euler_characteristic, -1);
  EXPECT_EQ(check_invariants(meshes[3].second).components, 2);
  EXPECT_EQ(check_invariants(meshes[2].second).euler_characteristic, 1);
}

TEST(Invariants, NamesDuplicateEdgeFromUncheckedFlip) {
  VertexId a, b, c, d;
  ClothMesh m = open_tetrahedron(a, b, c, d);
  // CGAL's flip_edge does not check that the new diagonal exists: flipping d-a creates b-c twice.
  HalfedgeId h = m.mesh().halfedge(a, d);
  ASSERT_NE(h, Mesh::null_halfedge());
  CGAL::Euler::flip_edge(h, m.mesh());
  InvariantReport r = check_invariants(m);
  ASSERT_TRUE(has_kind(r, "duplicate_edge")) << format_violations(r.violations);
  bool named = false;
  for (const auto& v : r.violations)
    if (v.kind == "duplicate_edge")
      named |= v.where == "edge " + std::to_string(std::min(b.idx(), c.idx())) + "-" +
                              std::to_string(std::max(b.idx(), c.idx()));
  EXPECT_TRUE(named) << format_violations(r.violations);
}

TEST(Invariants, NamesNonManifoldVertex) {
  // Two triangles sharing only vertex 0 (a bowtie).
  ClothMesh m;
  auto o = m.add_vertex(Point2(0, 0), Point3(0, 0, 0));
  auto a = m.add_vertex(Point2(1, 0), Point3(1, 0, 0));
  auto b = m.add_vertex(Point2(1, 1), Point3(1, 1, 0));
  auto c = m.add_vertex(Point2(-1, 0), Point3(-1, 0, 0));
  auto d = m.add_vertex(Point2(-1, -1), Point3(-1, -1, 0));
  ASSERT_NE(m.add_face(o, a, b), Mesh::null_face());
  ASSERT_NE(m.add_face(o, c, d), Mesh::null_face());
  InvariantReport r = check_invariants(m);
  ASSERT_TRUE(has_kind(r, "non_manifold_vertex")) << format_violations(r.violations);
  EXPECT_EQ(r.violations[0].where, "vertex " + std::to_string(o.idx()));
}

TEST(Invariants, NamesInvertedAndDegenerateMaterialTriangles) {
  ClothMesh m = sheet(2, 1);
  FaceId f0 = *m.mesh().faces().begin();
  auto vs = m.face_vertices(f0);
  // Move one vertex of the first face across the opposite edge in u: inverted.
  ClothMesh inv = m;
  Point2 a = inv.u(vs[0]), b = inv.u(vs[1]), c = inv.u(vs[2]);
  inv.u(vs[2]) = Point2(a.x() + b.x() - c.x(), a.y() + b.y() - c.y());
  InvariantReport r = check_invariants(inv);
  ASSERT_TRUE(has_kind(r, "inverted_material_triangle")) << format_violations(r.violations);
  // Exactly collinear: degenerate, even though its area is zero only up to rounding.
  ClothMesh deg = m;
  deg.u(vs[2]) = Point2(0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()));
  r = check_invariants(deg);
  EXPECT_TRUE(has_kind(r, "degenerate_material_triangle")) << format_violations(r.violations);
  EXPECT_EQ(r.violations[0].where, "face " + std::to_string(f0.idx()));
}

TEST(Invariants, ExactOrientationCatchesTinyInversion) {
  // A triangle whose signed area is below any float threshold but negative: the exact predicate
  // still says "inverted".
  ClothMesh m;
  auto a = m.add_vertex(Point2(0, 0), Point3(0, 0, 0));
  auto b = m.add_vertex(Point2(1, 0), Point3(1, 0, 0));
  auto c = m.add_vertex(Point2(0.5, -1e-300), Point3(0.5, 0, 0));
  m.add_face(a, b, c);
  EXPECT_TRUE(has_kind(check_invariants(m), "inverted_material_triangle"));
}

TEST(Invariants, NamesReferenceViolations) {
  ClothMesh m = sheet();
  // A pinned interior vertex (make_reference marks the sheet's corners preserved, so unpinning
  // one of those would leave it kept).
  VertexId pin;
  for (VertexId v : m.mesh().vertices())
    if (!m.mesh().is_border(v, true)) pin = v;
  ASSERT_NE(pin, Mesh::null_vertex());
  m.set_pinned(pin, true);
  InvariantReference ref = make_reference(m);
  ASSERT_TRUE(check_invariants(m, &ref).ok());

  ClothMesh removed = m;  // removing a face changes euler, area and (interior) boundary loops
  FaceId interior = FaceId(10);
  CGAL::Euler::remove_face(removed.mesh().halfedge(interior), removed.mesh());
  InvariantReport r = check_invariants(removed, &ref);
  EXPECT_TRUE(has_kind(r, "euler_characteristic")) << format_violations(r.violations);
  EXPECT_TRUE(has_kind(r, "material_area")) << format_violations(r.violations);

  ClothMesh unpinned = m;
  unpinned.set_pinned(pin, false);
  r = check_invariants(unpinned, &ref);
  ASSERT_TRUE(has_kind(r, "pinned_vertex_missing")) << format_violations(r.violations);

  ClothMesh moved = m;  // a boundary vertex in the middle of the bottom edge moves inward
  for (VertexId v : moved.mesh().vertices())
    if (moved.u(v).y() == 0.0 && moved.u(v).x() > 0.2 && moved.u(v).x() < 0.3)
      moved.u(v) = Point2(moved.u(v).x(), 0.01);
  r = check_invariants(moved, &ref);
  EXPECT_TRUE(has_kind(r, "boundary_moved")) << format_violations(r.violations);
  EXPECT_TRUE(has_kind(r, "material_area")) << format_violations(r.violations);
}

// make_reference marks exactly its corners preserved (the operations never remove a preserved
// vertex), on the outer boundary and around holes, and leaves the other vertices' flags alone.
TEST(Invariants, ReferenceMarksItsBoundaryCornersPreserved) {
  SheetSpec s;
  s.nx = s.ny = 11;
  s.holes.push_back({Eigen::Vector2d(0.3, 0.3), Eigen::Vector2d(0.6, 0.6)});
  ClothMesh m = build_cloth_mesh(make_sheet(s));
  VertexId handle;
  for (VertexId v : m.mesh().vertices())
    if (!m.mesh().is_border(v, true)) handle = v;
  m.set_preserved(handle, true);
  const InvariantReference ref = make_reference(m);
  ASSERT_GT(ref.boundary_corners.size(), 4u);  // the sheet's four and the hole's
  std::set<std::pair<double, double>> corners;
  for (const auto& c : ref.boundary_corners) corners.insert({c.x(), c.y()});
  EXPECT_EQ(corners.size(), ref.boundary_corners.size());
  EXPECT_TRUE(corners.count({6.0 / 11, 6.0 / 11})) << "the hole corner that is a corner only by rounding";
  std::size_t marked = 0;
  for (VertexId v : m.mesh().vertices()) {
    const bool corner = m.mesh().is_border(v, true) && corners.count({m.u(v).x(), m.u(v).y()});
    EXPECT_EQ(m.preserved(v), corner || v == handle) << "vertex " << v.idx();
    marked += corner;
  }
  EXPECT_EQ(marked, corners.size());
  EXPECT_EQ(ref.pinned_u.size(), 1u) << "pinned_u lists the vertices kept before the marking";
  EXPECT_TRUE(check_invariants(m, &ref).ok());
  // A caller that cleared the flags (a released handle on a corner) gets the corners marked again.
  for (VertexId v : m.mesh().vertices()) m.set_preserved(v, false);
  EXPECT_EQ(mark_reference_corners(m, ref), static_cast<long>(corners.size()));
  for (VertexId v : m.mesh().vertices())
    EXPECT_EQ(m.preserved(v), corners.count({m.u(v).x(), m.u(v).y()}) > 0) << "vertex " << v.idx();
  EXPECT_EQ(mark_reference_corners(m, ref), 0);
}

TEST(Invariants, NamesBoundaryLoopChangeAndMissingCorner) {
  ClothMesh m = sheet();
  InvariantReference ref = make_reference(m);
  ref.boundary_loops = 2;
  ref.boundary_corners.push_back(Eigen::Vector2d(0.5, 0.5));
  InvariantReport r = check_invariants(m, &ref);
  EXPECT_TRUE(has_kind(r, "boundary_loops"));
  EXPECT_TRUE(has_kind(r, "boundary_corner_missing"));
}

TEST(Invariants, NamesNonFiniteValues) {
  ClothMesh m = sheet();
  VertexId v = *std::next(m.mesh().vertices().begin(), 3);
  m.velocity(v) = Vector3(0, std::nan(""), 0);
  InvariantReport r = check_invariants(m);
  ASSERT_TRUE(has_kind(r, "non_finite_value"));
  EXPECT_EQ(r.violations[0].where, "vertex " + std::to_string(v.idx()));
}

TEST(Invariants, NamesNonTriangleFace) {
  ClothMesh m = sheet();
  // Join the two faces of an interior edge into a quad.
  for (EdgeId e : m.mesh().edges()) {
    if (m.mesh().is_border(e)) continue;
    CGAL::Euler::join_face(m.mesh().halfedge(e), m.mesh());
    break;
  }
  EXPECT_TRUE(has_kind(check_invariants(m), "non_triangle_face"));
}

TEST(Invariants, NamesBrokenHalfedgePointers) {
  ClothMesh m = sheet();
  HalfedgeId h = *m.mesh().halfedges().begin();
  HalfedgeId n = m.mesh().next(h);
  m.mesh().set_next(h, m.mesh().next(n));  // skip one halfedge: prev(next(h)) != h
  InvariantReport r = check_invariants(m);
  ASSERT_TRUE(has_kind(r, "invalid_halfedge")) << format_violations(r.violations);
}

TEST(Invariants, NamesInconsistentOrientation) {
  ClothMesh m = sheet();
  // Redirect one interior halfedge to the wrong vertex: its face cycle no longer chains.
  for (HalfedgeId h : m.mesh().halfedges()) {
    if (m.mesh().is_border(h) || m.mesh().is_border(m.mesh().opposite(h))) continue;
    m.mesh().set_target(h, m.mesh().target(m.mesh().next(h)));
    break;
  }
  InvariantReport r = check_invariants(m);
  EXPECT_TRUE(has_kind(r, "inconsistent_orientation") || has_kind(r, "non_manifold_vertex"))
      << format_violations(r.violations);
  EXPECT_TRUE(has_kind(r, "inconsistent_orientation")) << format_violations(r.violations);
}
