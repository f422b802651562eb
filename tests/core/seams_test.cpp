// Seams (issue 14): panels sewn into one garment through shared OBJ `v` lines. Reading makes one
// material vertex per panel side on a shared world node and marks the sewn boundary edges;
// writing and reading again gives the same file bit for bit; broken seams in a file are named
// violations of validate_soup, and broken seams in memory named violations of check_invariants.
#include <gtest/gtest.h>

#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/iterator.h>

#include <cmath>
#include <sstream>
#include <string>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/soup.hpp"
#include "test_support.hpp"

using namespace loom::core;

namespace {

// A tube of two panels, each n x n quads of the material rectangle [0, 0.5] x [0, 1] (panel B
// shifted by 0.75 in u), sewn along both long sides: the OBJ a garment tool would write (one `v`
// per world point, one `vt` per panel corner).
std::string tube_obj(int n) {
  std::ostringstream o;
  o.precision(17);
  const double r = 1.0 / (2 * M_PI);
  // world points: a ring of 2n columns x (n + 1) rows
  for (int j = 0; j <= n; ++j)
    for (int c = 0; c < 2 * n; ++c)
      o << "v " << r * std::cos(M_PI * c / n) << ' ' << r * std::sin(M_PI * c / n) << ' ' << double(j) / n << '\n';
  for (int p = 0; p < 2; ++p)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) o << "vt " << 0.75 * p + 0.5 * i / n << ' ' << double(j) / n << '\n';
  auto v = [&](int p, int i, int j) { return j * 2 * n + (p * n + i) % (2 * n) + 1; };
  auto t = [&](int p, int i, int j) { return p * (n + 1) * (n + 1) + j * (n + 1) + i + 1; };
  for (int p = 0; p < 2; ++p)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        auto c = [&](int di, int dj) {
          return std::to_string(v(p, i + di, j + dj)) + "/" + std::to_string(t(p, i + di, j + dj));
        };
        o << "f " << c(0, 0) << ' ' << c(1, 0) << ' ' << c(1, 1) << '\n';
        o << "f " << c(0, 0) << ' ' << c(1, 1) << ' ' << c(0, 1) << '\n';
      }
  return o.str();
}

TriangleSoup parse(const std::string& text) {
  std::istringstream in(text);
  return parse_obj(in, "tube.obj");
}

std::string written(const ClothMesh& m) {
  std::ostringstream o;
  write_obj(m, o);
  return o.str();
}

int sewn_count(const ClothMesh& m) {
  int n = 0;
  for (HalfedgeId h : m.mesh().halfedges()) n += m.seam(h);
  return n;
}


}  // namespace

TEST(Seams, ATubeOfTwoPanelsReadsAsSewnPanels) {
  const int n = 3;
  const TriangleSoup s = parse(tube_obj(n));
  EXPECT_EQ(s.x.size(), std::size_t(2 * (n + 1) * (n + 1)));
  ASSERT_EQ(s.node.size(), s.x.size());
  EXPECT_TRUE(validate_soup(s).empty()) << format_violations(validate_soup(s));
  const ClothMesh m = build_cloth_mesh(s);
  EXPECT_TRUE(m.has_seams());
  EXPECT_EQ(sewn_count(m), 2 * 2 * n) << "two seams of n edges, each sewn on both panels";
  const InvariantReport r = check_invariants(m);
  EXPECT_TRUE(r.ok()) << format_violations(r.violations);
  EXPECT_EQ(r.components, 2) << "two panels in material space";
  for (HalfedgeId h : m.mesh().halfedges()) {
    if (!m.seam(h)) continue;
    const HalfedgeId p = m.seam_partner(h);
    ASSERT_NE(p, HalfedgeId());
    EXPECT_EQ(m.seam_partner(p), h) << "partners are mutual";
    EXPECT_EQ(m.x(m.mesh().source(h)), m.x(m.mesh().target(p))) << "the same world points, crosswise";
  }
}

TEST(Seams, WritingAndReadingAgainIsBitForBit) {
  const std::string first = written(build_cloth_mesh(parse(tube_obj(4))));
  const ClothMesh again = build_cloth_mesh(parse(first));
  EXPECT_EQ(written(again), first);
  EXPECT_EQ(sewn_count(again), 2 * 2 * 4);
  // One `v` per world point: 2n x (n + 1) of them, and one `vt` per material vertex.
  std::istringstream in(first);
  int v = 0, vt = 0;
  for (std::string line; std::getline(in, line);) v += line.rfind("v ", 0) == 0, vt += line.rfind("vt ", 0) == 0;
  EXPECT_EQ(v, 8 * 5);
  EXPECT_EQ(vt, 2 * 5 * 5);
}

TEST(Seams, BrokenSeamsInAFileAreNamed) {
  // Three panels on one world edge (1-2).
  const TriangleSoup three = parse(
      "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\n"
      "vt 0 0\nvt 1 0\nvt 0.5 1\nvt 11 0\nvt 10 0\nvt 10.5 -1\nvt 20 0\nvt 21 0\nvt 20.5 1\n"
      "f 1/1 2/2 3/3\nf 2/4 1/5 4/6\nf 1/7 2/8 5/9\n");
  EXPECT_TRUE(loom::test::has_violation(validate_soup(three), "seam_non_manifold")) << format_violations(validate_soup(three));
  // An interior vertex of a panel glued to another panel's corner.
  const TriangleSoup interior = parse(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 0\nv 2 2 0\nv 3 2 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvt 10 10\nvt 11 10\nvt 10 11\n"
      "f 1/1 2/2 5/5\nf 2/2 3/3 5/5\nf 3/3 4/4 5/5\nf 4/4 1/1 5/5\nf 5/6 6/7 7/8\n");
  EXPECT_TRUE(loom::test::has_violation(validate_soup(interior), "seam_vertex")) << format_violations(validate_soup(interior));
  EXPECT_THROW(build_cloth_mesh(interior), loom::MeshError);
  // A dart: one panel sewn to itself along two edges that meet at a vertex with one vt.
  const TriangleSoup dart = parse("v 0 0 1\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 2/4\n");
  const auto dv = validate_soup(dart);
  ASSERT_TRUE(loom::test::has_violation(dv, "seam_vertex")) << format_violations(dv);
  EXPECT_NE(format_violations(dv).find("a dart"), std::string::npos) << format_violations(dv);
}

TEST(Seams, BrokenSeamsInMemoryAreNamed) {
  const ClothMesh good = build_cloth_mesh(parse(tube_obj(3)));
  VertexId seam_vertex;
  for (VertexId v : good.mesh().vertices())
    if (good.node(v) >= 0) seam_vertex = v;
  ASSERT_NE(seam_vertex, VertexId());
  {  // one side moves: the seam opens in the world
    ClothMesh m = good;
    m.x(seam_vertex) = Point3(m.x(seam_vertex).x() + 0.01, m.x(seam_vertex).y(), m.x(seam_vertex).z());
    EXPECT_TRUE(loom::test::has_violation(check_invariants(m).violations, "seam_open"));
  }
  {  // one half no longer sewn: its partner has none
    ClothMesh m = good;
    for (HalfedgeId h : m.mesh().halfedges())
      if (m.seam(h)) {
        m.set_seam(h, false);
        break;
      }
    EXPECT_TRUE(loom::test::has_violation(check_invariants(m).violations, "seam_partner"));
  }
  {  // a node left with one vertex
    ClothMesh m = good;
    m.set_node(seam_vertex, m.new_node());
    const auto vs = check_invariants(m).violations;
    EXPECT_TRUE(loom::test::has_violation(vs, "seam_vertex")) << format_violations(vs);
  }
  {  // a sewn flag on an interior halfedge
    ClothMesh m = good;
    for (HalfedgeId h : m.mesh().halfedges())
      if (!m.mesh().is_border(m.mesh().edge(h))) {
        m.set_seam(h, true);
        break;
      }
    EXPECT_TRUE(loom::test::has_violation(check_invariants(m).violations, "seam_partner"));
  }
}

TEST(Seams, CopiesAndGarbageCollectionKeepTheNodeIndex) {
  ClothMesh m = build_cloth_mesh(parse(tube_obj(3)));
  ClothMesh copy = m;
  EXPECT_TRUE(check_invariants(copy).ok()) << "a copy keeps the index";
  // Remove the faces around a rim vertex of the first panel (not on a seam): CGAL removes the
  // vertex, and collect_garbage renumbers every later vertex, those of the second panel's
  // seams among them; the node index must follow.
  Mesh& mesh = copy.mesh();
  VertexId rim;
  for (VertexId v : mesh.vertices())
    if (copy.node(v) < 0 && mesh.is_border(v, false) && rim == VertexId()) rim = v;
  ASSERT_NE(rim, VertexId());
  std::vector<HalfedgeId> faces;
  for (HalfedgeId h : CGAL::halfedges_around_target(rim, mesh))
    if (!mesh.is_border(h)) faces.push_back(h);
  for (HalfedgeId h : faces) CGAL::Euler::remove_face(h, mesh);
  ASSERT_TRUE(mesh.is_removed(rim));
  for (VertexId v : mesh.vertices())  // Surface_mesh's convention, which remove_face does not keep
    for (HalfedgeId h : CGAL::halfedges_around_target(v, mesh))
      if (mesh.is_border(h)) mesh.set_halfedge(v, h);
  const int seam_vertices_before = [&] {
    int n = 0;
    for (VertexId v : mesh.vertices()) n += copy.node(v) >= 0;
    return n;
  }();
  copy.collect_garbage();
  ASSERT_FALSE(mesh.has_garbage());
  const InvariantReport r = check_invariants(copy);
  EXPECT_TRUE(r.ok()) << format_violations(r.violations);
  int seam_vertices = 0;
  for (VertexId v : copy.mesh().vertices())
    if (copy.node(v) >= 0) {
      ++seam_vertices;
      EXPECT_EQ(copy.node_vertices(copy.node(v)).size(), 2u);
      for (VertexId w : copy.node_vertices(copy.node(v))) EXPECT_EQ(copy.node(w), copy.node(v)) << "a renumbered index";
    }
  EXPECT_EQ(seam_vertices, seam_vertices_before);
}
