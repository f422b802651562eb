// OBJ reading and writing: round trips, material coordinates, and a clear error for every bad input.
#include <gtest/gtest.h>

#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/sheet.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::core;

namespace {

TriangleSoup parse(const std::string& text, const ObjReadOptions& opt = {}) {
  std::istringstream in(text);
  return parse_obj(in, "mesh.obj", opt);
}

// Expects parse_obj to throw a ParseError at `line` whose message contains `needle`.
void expect_parse_error(const std::string& text, int line, const std::string& needle) {
  try {
    parse(text);
    FAIL() << "no error for:\n" << text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mesh.obj"), std::string::npos) << e.what();
  }
}

std::vector<Violation> violations_of(const std::string& text) { return validate_soup(parse(text)); }


const char* kSquare =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

}  // namespace

TEST(ObjRead, SquareWithVtScaled) {
  ObjReadOptions opt;
  opt.uv_scale = 0.5;
  TriangleSoup s = parse(kSquare, opt);
  ASSERT_EQ(s.u.size(), 4u);
  EXPECT_DOUBLE_EQ(s.u[2].x(), 0.5);
  EXPECT_DOUBLE_EQ(s.u[2].y(), 0.5);
  EXPECT_TRUE(validate_soup(s).empty());
}

TEST(ObjRead, FlatMeshWithoutVtTakesItsPlane) {
  // A square in the plane y = 2, faces counter-clockwise seen from -y.
  TriangleSoup s = parse("v 0 2 0\nv 1 2 0\nv 1 2 1\nv 0 2 1\nf 1 2 3\nf 1 3 4\n");
  EXPECT_TRUE(validate_soup(s).empty()) << format_violations(validate_soup(s));
  ClothMesh m = build_cloth_mesh(s);
  EXPECT_NEAR(check_invariants(m).material_area, 1.0, 1e-12);
  // Edge lengths are preserved by the in-plane material coordinates.
  EXPECT_NEAR((s.u[1] - s.u[0]).norm(), 1.0, 1e-12);
  EXPECT_NEAR((s.u[3] - s.u[0]).norm(), 1.0, 1e-12);
}

TEST(ObjRead, CurvedMeshWithoutVtIsRejected) {
  std::istringstream in("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n");
  EXPECT_THROW(parse_obj(in, "curved.obj"), MeshError);
}

TEST(ObjRead, IgnoresCommentsNormalsGroups) {
  TriangleSoup s = parse(
      "# header\nmtllib x.mtl\no sheet\ng g1\ns off\nusemtl m\nv 0 0 0 # comment\nv 1 0 0\nv 0 1 0\n"
      "vn 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1/1 2/2/1 3/3/1\n");
  EXPECT_EQ(s.tris.size(), 1u);
  TriangleSoup t = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf -3 -2 -1\n");
  EXPECT_EQ(t.tris.size(), 2u);
  EXPECT_EQ(t.tris[1][0], 0);
}

TEST(ObjRead, BadInputsGiveFileAndLine) {
  expect_parse_error("v 0 0 0\nv 1 0\n", 2, "malformed vertex");
  expect_parse_error("v 0 0 0\nv 1 zero 0\n", 2, "malformed number 'zero'");
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "out of range");
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", 4, "out of range");
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", 5, "triangles only");
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "fewer than 3");
  expect_parse_error("v 0 nan 0\n", 1, "non-finite");
  expect_parse_error("v 0 0 inf\n", 1, "non-finite");
  expect_parse_error("vt 0 -inf\n", 1, "non-finite");
  expect_parse_error("", 0, "empty");
  expect_parse_error("# nothing but a comment\n\n", 0, "empty");
  expect_parse_error("v 0 0 0\nv 1 0 0\n", 0, "no faces");
  expect_parse_error("v 0 0 0\nbogus 1 2\n", 2, "unknown OBJ statement 'bogus'");
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/2\n", 5, "texture coordinate index 2");
  expect_parse_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3\n", 7, "some corners only");
}

TEST(ObjRead, AVertexWithTwoMaterialPointsIsASeamNode) {
  // Vertex 1 is used with vt 1 and vt 5 (different coordinates): two material vertices of one
  // world node, the second appended after every `v`.
  const TriangleSoup s = parse(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
      "f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n");
  ASSERT_EQ(s.x.size(), 5u);
  EXPECT_EQ(s.node, (std::vector<int>{0, 1, 2, 3, 0}));
  EXPECT_EQ(s.x[4], s.x[0]);
  EXPECT_EQ(s.u[4], Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(s.tris[1][0], 4);
  EXPECT_EQ(s.x_line[4], 1) << "the extra material vertex names its v line";
  expect_parse_error(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
      "f 1/1 2/2 3/3\nf 1/5 3/3 4/4\nvt 0.5 0.5\n",
      10, "out of range");  // vt 5 is defined after its use
  // Two different vt indices with the same coordinates are one material point, not a seam.
  const TriangleSoup one = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0 0\nf 1/1 2/2 3/3\nf 1/4 3/3 2/2\n");
  EXPECT_EQ(one.x.size(), 3u);
  EXPECT_TRUE(one.node.empty());
}

TEST(ObjValidate, NamesNonManifoldEdge) {
  // Three faces on edge 1-2 (a fin); material coordinates given so only topology is at fault.
  auto vs = violations_of(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0 -1\nvt 0.5 1\n"
      "f 1/1 2/2 3/3\nf 2/2 1/1 4/4\nf 1/1 2/2 5/5\n");
  ASSERT_TRUE(loom::test::has_violation(vs, "non_manifold_edge", "edge 0-1")) << format_violations(vs);
  // The message names the faces and their lines.
  bool lines = false;
  for (const auto& v : vs) lines |= v.detail.find("mesh.obj:13") != std::string::npos;
  EXPECT_TRUE(lines) << format_violations(vs);
}

TEST(ObjValidate, NamesNonManifoldVertex) {
  auto vs = violations_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n");
  EXPECT_TRUE(loom::test::has_violation(vs, "non_manifold_vertex", "vertex 0")) << format_violations(vs);
}

TEST(ObjValidate, NamesInconsistentOrientation) {
  auto vs = violations_of("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\nf 4 3 1\n");
  EXPECT_FALSE(vs.empty());
  auto vs2 = violations_of(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 3/3 1/1 4/4\n");
  EXPECT_TRUE(loom::test::has_violation(vs2, "inconsistent_orientation", "edge 0-2")) << format_violations(vs2);
}

TEST(ObjValidate, NamesInvertedAndDegenerateMaterialTriangles) {
  auto inv = violations_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 0 1\nvt 1 0\nf 1/1 2/2 3/3\n");
  ASSERT_TRUE(loom::test::has_violation(inv, "inverted_material_triangle", "face 0 (mesh.obj:7)")) << format_violations(inv);
  auto deg = violations_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvt 2 2\nf 1/1 2/2 3/3\n");
  EXPECT_TRUE(loom::test::has_violation(deg, "degenerate_material_triangle", "face 0")) << format_violations(deg);
}

TEST(ObjValidate, NamesRepeatedAndIsolatedVertices) {
  auto vs = violations_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 0\nf 1 2 3\nf 1 1 2\n");
  EXPECT_TRUE(loom::test::has_violation(vs, "degenerate_face", "face 1")) << format_violations(vs);
  EXPECT_TRUE(loom::test::has_violation(vs, "isolated_vertex", "vertex 3")) << format_violations(vs);
}

TEST(ObjValidate, BuildThrowsWithEveryProblem) {
  std::istringstream in("v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n");
  try {
    build_cloth_mesh(parse_obj(in, "bowtie.obj"));
    FAIL();
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("non_manifold_vertex at vertex 0"), std::string::npos) << e.what();
  }
}

TEST(ObjWrite, RoundTripKeepsPositionsMaterialAndTopology) {
  SheetSpec spec;
  spec.nx = 5;
  spec.ny = 4;
  spec.width = 0.7;
  ClothMesh m = build_cloth_mesh(make_sheet(spec));
  // Give world positions a shape so x and u differ.
  for (VertexId v : m.mesh().vertices()) {
    const Point2& u = m.u(v);
    m.x(v) = Point3(u.x(), 0.1 * std::sin(7 * u.x()), u.y() + 1.0 / 3.0);
  }
  std::string dir = loom::test::temp_dir();
  write_obj(m, dir + "/m.obj", 2.0);
  ObjReadOptions opt;
  opt.uv_scale = 2.0;
  ClothMesh r = read_obj(dir + "/m.obj", opt);
  ASSERT_EQ(r.num_vertices(), m.num_vertices());
  ASSERT_EQ(r.num_faces(), m.num_faces());
  auto it = r.mesh().vertices().begin();
  for (VertexId v : m.mesh().vertices()) {
    VertexId w = *it++;
    EXPECT_EQ(m.x(v), r.x(w));  // 17 significant digits: bit-exact
    EXPECT_EQ(m.u(v), r.u(w));
  }
  auto fit = r.mesh().faces().begin();
  for (FaceId f : m.mesh().faces()) {
    auto a = m.face_vertices(f);
    auto b = r.face_vertices(*fit++);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(a[k].idx(), b[k].idx());
  }
}

TEST(ObjWrite, UnwritablePathThrows) {
  ClothMesh m = build_cloth_mesh(make_sheet(SheetSpec{}));
  EXPECT_THROW(write_obj(m, "/nonexistent-dir/x.obj"), Error);
}

TEST(ObjRead, MissingFileIsAParseError) {
  EXPECT_THROW(read_obj_soup("/nonexistent/file.obj"), ParseError);
}

TEST(ObjIo, DirectoriesAndDevicesAreRefusedBeforeReading) {
  const std::string dir = loom::test::temp_dir();
  for (const std::string& path : {dir, std::string("/dev/zero")}) {
    try {
      read_obj_soup(path);
      FAIL() << "no error for " << path;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST(ObjIo, ByteOrderMarkIsSkippedInBothDialects) {
  const std::string text = "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_EQ(parse(text).x.size(), 3u);
  ObjReadOptions arcsim;
  arcsim.dialect = ObjDialect::Arcsim;
  EXPECT_EQ(parse(text, arcsim).tris.size(), 1u);
  // Elsewhere than at the start of the file it is still an unknown statement.
  expect_parse_error("v 0 0 0\n\xEF\xBB\xBFv 1 0 0\n", 2, "unknown OBJ statement");
}
