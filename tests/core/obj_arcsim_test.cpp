// The ARCSim 0.2.1 OBJ dialect (ARCSIM_FORMAT.md §7, §9.2-§9.3): every extra line into ObjExtras,
// ARCSim's fan triangulation, u = (x, y) without vt, and a ParseError with its line for every
// input the reference would get wrong. The meshes are written here by hand.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::core;

namespace {

ObjReadOptions arcsim(bool material = true) {
  ObjReadOptions opt;
  opt.dialect = ObjDialect::Arcsim;
  opt.material = material;
  return opt;
}

TriangleSoup parse(const std::string& text, ObjExtras* extras = nullptr, const ObjReadOptions& opt = arcsim()) {
  std::istringstream in(text);
  return parse_obj(in, "a.obj", opt, extras);
}

// Expects the ARCSim dialect to throw a ParseError at `line` whose message contains `needle`.
void expect_error(const std::string& text, int line, const std::string& needle,
                  const ObjReadOptions& opt = arcsim()) {
  try {
    parse(text, nullptr, opt);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("a.obj"), std::string::npos) << e.what();
  }
}

using Tri = std::array<int, 3>;

// z of the world normal of triangle t (the test polygons lie in z = 0, counter-clockwise).
double normal_z(const TriangleSoup& s, int t) {
  const auto& tr = s.tris[t];
  return (s.x[tr[1]] - s.x[tr[0]]).cross(s.x[tr[2]] - s.x[tr[0]]).z();
}

// Three nodes and a triangle on them, for the "last element" lines.
const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

}  // namespace

TEST(ObjArcsim, ReadsEveryElementLine) {
  ObjExtras ex;
  TriangleSoup s = parse(
      "v 0 0 0\n"           // 1
      "nv 1 2 3\n"          // 2
      "ny 0 0 0.5\n"        // 3
      "nl 7\n"              // 4
      "v 1 0 0\n"           // 5
      "v 1 1 0\n"           // 6
      "v 0 1 0\n"           // 7
      "vt 0 0\nvl 3\n"      // 8, 9
      "vt 2 0\nvt 2 2\nvt 0 2\n"  // 10-12
      "e 3 1\n"             // 13
      "ea 0.25\ned 0.5\nel 2\n"   // 14-16
      "e 1 2\n"             // 17
      "f 1/1 2/2 3/3\n"     // 18
      "tl 1\nts 1 2 3 4\ntd 0.125\n"  // 19-21
      "f 1/1 3/3 4/4\n"     // 22
      "fl 2\nfs 5 6 7 8\nfd 0.75\n",  // 23-25
      &ex);
  ASSERT_EQ(s.x.size(), 4u);
  ASSERT_EQ(s.tris.size(), 2u);
  EXPECT_EQ(s.tris[0], (Tri{0, 1, 2}));
  EXPECT_EQ(s.tri_line, (std::vector<int>{18, 22}));
  EXPECT_EQ(ex.node_label, (std::vector<int>{7, 0, 0, 0}));
  EXPECT_EQ(ex.node_velocity[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ex.node_velocity[1], Eigen::Vector3d::Zero());
  EXPECT_EQ(ex.node_plastic[0], Eigen::Vector3d(0, 0, 0.5));
  EXPECT_EQ(ex.node_plastic[2], s.x[2]);  // y = x by default
  EXPECT_EQ(ex.vert_label, (std::vector<int>{3, 0, 0, 0}));
  ASSERT_EQ(ex.edges.size(), 2u);
  EXPECT_EQ(ex.edges[0].a, 2);  // end order of the e line, 0-based
  EXPECT_EQ(ex.edges[0].b, 0);
  EXPECT_EQ(ex.edges[0].rest_angle, 0.25);
  EXPECT_EQ(ex.edges[0].damage, 0.5);
  EXPECT_EQ(ex.edges[0].label, 2);
  EXPECT_EQ(ex.edges[0].line, 13);
  EXPECT_EQ(ex.edges[1].a, 0);
  EXPECT_EQ(ex.edges[1].rest_angle, 0.0);
  EXPECT_EQ(ex.edges[1].label, 0);
  EXPECT_EQ(ex.face_label, (std::vector<int>{1, 2}));
  Eigen::Matrix2d S0, S1;
  S0 << 1, 2, 3, 4;  // row-major
  S1 << 5, 6, 7, 8;
  EXPECT_EQ(ex.face_plastic_curvature[0], S0);
  EXPECT_EQ(ex.face_plastic_curvature[1], S1);
  EXPECT_EQ(ex.face_damage, (std::vector<double>{0.125, 0.75}));
  EXPECT_TRUE(ex.has_plastic_data);
  // vt are metres: u = vt * uv_scale (1).
  EXPECT_EQ(s.u[2], Eigen::Vector2d(2, 2));
  EXPECT_TRUE(validate_soup(s).empty()) << format_violations(validate_soup(s));
  // A non-zero nv in a cloth mesh is overwritten by the scene: warned, with its line.
  ASSERT_EQ(ex.warnings.size(), 1u);
  EXPECT_NE(ex.warnings[0].find("a.obj:2"), std::string::npos) << ex.warnings[0];
}

TEST(ObjArcsim, VvIsTheOldNameOfNv) {
  ObjExtras ex;
  parse("v 0 0 0\nvv 0 0 -1\nv 1 0 0\nvv 0 0 0\nv 0 1 0\nf 1 2 3\n", &ex);
  EXPECT_EQ(ex.node_velocity[0], Eigen::Vector3d(0, 0, -1));
  EXPECT_EQ(ex.node_velocity[1], Eigen::Vector3d::Zero());
  // Obstacles (no material) keep their velocities without a warning.
  ObjExtras obstacle;
  parse("v 0 0 0\nvv 0 0 -1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", &obstacle, arcsim(false));
  EXPECT_EQ(obstacle.node_velocity[0], Eigen::Vector3d(0, 0, -1));
  EXPECT_TRUE(obstacle.warnings.empty());
}

TEST(ObjArcsim, DefaultsWithoutExtraLines) {
  ObjExtras ex;
  ex.warnings.push_back("stale");  // overwritten
  TriangleSoup s = parse(std::string(kTri) + "f 1 2 3\n", &ex);
  EXPECT_EQ(ex.node_label, (std::vector<int>{0, 0, 0}));
  EXPECT_EQ(ex.node_plastic, s.x);
  EXPECT_EQ(ex.node_velocity.size(), 3u);
  EXPECT_EQ(ex.face_label, (std::vector<int>{0}));
  EXPECT_EQ(ex.face_plastic_curvature[0], Eigen::Matrix2d::Zero());
  EXPECT_EQ(ex.face_damage, (std::vector<double>{0.0}));
  EXPECT_TRUE(ex.edges.empty());
  EXPECT_FALSE(ex.has_plastic_data);
  EXPECT_TRUE(ex.warnings.empty());
}

TEST(ObjArcsim, PlasticDataFlag) {
  auto flag = [](const std::string& extra_after_v1, const std::string& extra_after_f = "") {
    ObjExtras ex;
    parse("v 0 0 0\n" + extra_after_v1 + "v 1 0 0\nv 0 1 0\ne 1 2\nf 1 2 3\n" + extra_after_f, &ex);
    return ex.has_plastic_data;
  };
  EXPECT_FALSE(flag("ny 0 0 0\n"));  // y = x
  EXPECT_TRUE(flag("ny 0 0 1e-3\n"));
  EXPECT_FALSE(flag("", "ts 0 0 0 0\ntd 0\n"));
  EXPECT_TRUE(flag("", "ts 0 0 0 2\n"));
  EXPECT_TRUE(flag("", "td 0.1\n"));
  ObjExtras ex;
  parse("v 0 0 0\nv 1 0 0\nv 0 1 0\ne 1 2\ned 0\nea 1\nf 1 2 3\n", &ex);
  EXPECT_FALSE(ex.has_plastic_data);  // a rest angle alone is not plastic state
  parse("v 0 0 0\nv 1 0 0\nv 0 1 0\ne 1 2\ned 0.3\nf 1 2 3\n", &ex);
  EXPECT_TRUE(ex.has_plastic_data);
}

TEST(ObjArcsim, CommentsAndIgnoredLines) {
  ObjExtras ex;
  TriangleSoup s = parse(
      "# header\n   # indented comment\n\t#tab\nmtllib m.mtl\no cloth\ng part\ns 1\nusemtl red\n"
      "v 0 0 0 # trailing comment\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvp 0.5\nvu 1 2 3\nt 4 5\nl 1 2\n"
      "\n  \nf 1 2 3\n",
      &ex);
  EXPECT_EQ(s.tris.size(), 1u);
  EXPECT_EQ(s.x[0], Eigen::Vector3d::Zero());
}

TEST(ObjArcsim, UnknownKeywordStillRejected) {
  expect_error(std::string(kTri) + "f 1 2 3\nvx 1\n", 5, "unknown OBJ statement 'vx'");
  expect_error(std::string(kTri) + "F 1 2 3\n", 4, "unknown OBJ statement 'F'");
}

TEST(ObjArcsim, TriangleKeepsItsCornerOrder) {
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 2 3 1\n");
  EXPECT_EQ(s.tris[0], (Tri{1, 2, 0}));
}

TEST(ObjArcsim, QuadRootIsTheCornerWithTheBestFan) {
  // Quad P0 (0,0), P1 (1,0), P2 (3,1), P3 (0,1). By hand:
  //  root 0 or 2 (diagonal P0-P2): triangle P0 P1 P2 has angle atan(1/2) - atan(1/3) = 8.13 deg at P2;
  //  root 1 or 3 (diagonal P1-P3): P1 P2 P3 has 26.57, 45, 108.43 deg; P1 P3 P0 has 45, 45, 90.
  // So the root is P1 (the first of 1 and 3): triangles (P1 P2 P3), (P1 P3 P0).
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 3 1 0\nv 0 1 0\nf 1 2 3 4\n");
  ASSERT_EQ(s.tris.size(), 2u);
  EXPECT_EQ(s.tris[0], (Tri{1, 2, 3}));
  EXPECT_EQ(s.tris[1], (Tri{1, 3, 0}));
  EXPECT_EQ(s.tri_line, (std::vector<int>{5, 5}));
  for (int t = 0; t < 2; ++t) EXPECT_GT(normal_z(s, t), 0.0);  // winding kept
  // Listing the corners from P1 gives the same triangles, now with root corner 1 = P1.
  TriangleSoup r = parse("v 0 0 0\nv 1 0 0\nv 3 1 0\nv 0 1 0\nf 2 3 4 1\n");
  EXPECT_EQ(r.tris, s.tris);
  // A rectangle ties every root: the first corner wins.
  TriangleSoup q = parse("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n");
  EXPECT_EQ(q.tris[0], (Tri{0, 1, 2}));
  EXPECT_EQ(q.tris[1], (Tri{0, 2, 3}));
}

TEST(ObjArcsim, PentagonRootAndTies) {
  // House P0 (0,0), P1 (2,0), P2 (2,1), P3 (1,2), P4 (0,1). The smallest angle of each fan, by
  // hand (a = atan(1/2) = 26.57 deg, b = 45 - a = 18.43 deg):
  //  root P0: P0 P3 P4 has b at P3 (a at P0, 135 at P4)                        -> b
  //  root P1: P1 P2 P3 has b at P3 (a at P1, 135 at P2)                        -> b
  //  root P2: P2 P3 P4 (45, 90, 45), P2 P4 P0 (a, 90, 90 - a), P2 P0 P1 (.., a, 90) -> a
  //  root P3: P3 P4 P0 has b at P3                                             -> b
  //  root P4: P4 P0 P1 (a at P1), P4 P1 P2 (a at P4), P4 P2 P3 (45, 45, 90)    -> a
  // P2 and P4 tie at atan(1/2); the first, P2, is the root.
  TriangleSoup s = parse("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n");
  ASSERT_EQ(s.tris.size(), 3u);
  EXPECT_EQ(s.tris[0], (Tri{2, 3, 4}));
  EXPECT_EQ(s.tris[1], (Tri{2, 4, 0}));
  EXPECT_EQ(s.tris[2], (Tri{2, 0, 1}));
  for (int t = 0; t < 3; ++t) EXPECT_GT(normal_z(s, t), 0.0);
  // Clockwise polygon: the same rule, the winding stays clockwise.
  TriangleSoup cw = parse("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 5 4 3 2 1\n", nullptr, arcsim(false));
  for (int t = 0; t < 3; ++t) EXPECT_LT(normal_z(cw, t), 0.0);
}

TEST(ObjArcsim, FaceDataAfterPolygonLabelsItsLastTriangleAndWarns) {
  ObjExtras ex;
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 3 1 0\nv 0 1 0\nf 1 2 3 4\ntl 1\nts 1 0 0 1\n", &ex);
  EXPECT_EQ(ex.face_label, (std::vector<int>{0, 1}));
  EXPECT_EQ(ex.face_plastic_curvature[0], Eigen::Matrix2d::Zero());
  EXPECT_EQ(ex.face_plastic_curvature[1], Eigen::Matrix2d::Identity());
  ASSERT_EQ(ex.warnings.size(), 2u);
  EXPECT_NE(ex.warnings[0].find("a.obj:6"), std::string::npos) << ex.warnings[0];
  EXPECT_NE(ex.warnings[0].find("last triangle"), std::string::npos) << ex.warnings[0];
  EXPECT_NE(ex.warnings[0].find("line 5"), std::string::npos) << ex.warnings[0];
  // After a triangle: no warning.
  parse(std::string(kTri) + "f 1 2 3\ntl 1\n", &ex);
  EXPECT_TRUE(ex.warnings.empty());
}

TEST(ObjArcsim, FacesWithoutVtUseXY) {
  // A tilted triangle: the Loom dialect would unfold its plane; ARCSim projects to (x, y).
  ObjReadOptions opt = arcsim();
  opt.uv_scale = 10.0;  // applies to vt only
  ObjExtras ex;
  TriangleSoup s = parse("v 0 0 0\nnl 4\nv 2 0 1\nv 0 3 2\nf 1 2 3\n", &ex, opt);
  ASSERT_EQ(s.u.size(), 3u);
  EXPECT_EQ(s.u[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(s.u[1], Eigen::Vector2d(2, 0));
  EXPECT_EQ(s.u[2], Eigen::Vector2d(0, 3));
  EXPECT_EQ(ex.vert_label, (std::vector<int>{4, 0, 0}));  // the made point inherits the node label
  EXPECT_TRUE(validate_soup(s).empty());
}

TEST(ObjArcsim, MixedFaces) {
  ObjReadOptions opt = arcsim();
  opt.uv_scale = 0.5;
  // Face 1 gives vt for nodes 1-3; face 2 gives none, so node 1 and 3 reuse their vt and node 4
  // gets (x, y) = (0, 0.5), which is also where vt*uv_scale would put it.
  TriangleSoup s = parse(
      "v 0 0 0\nv 0.5 0 0\nv 0.5 0.5 0\nv 0 0.5 0\nvt 0 0\nvt 1 0\nvt 1 1\n"
      "f 1/1 2/2 3/3\nf 1 3 4\n",
      nullptr, opt);
  EXPECT_EQ(s.u[1], Eigen::Vector2d(0.5, 0));
  EXPECT_EQ(s.u[2], Eigen::Vector2d(0.5, 0.5));
  EXPECT_EQ(s.u[3], Eigen::Vector2d(0, 0.5));
  EXPECT_TRUE(validate_soup(s).empty()) << format_violations(validate_soup(s));
  // Corners of one face may mix too; `n//vn` counts as no vt.
  TriangleSoup t = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2//1 3\n");
  EXPECT_EQ(t.u[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(t.u[2], Eigen::Vector2d(0, 1));
  // Two vt with the same coordinates on one node are one material point, not a seam.
  EXPECT_NO_THROW(parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0 0\nf 1/1 2/2 3/3\nf 1/4 3/3 2/2\n"
                        "f 1/4 2/2 3/3\n"));
}

TEST(ObjArcsim, SeamIsRejected) {
  expect_error(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 5 5\n"
      "f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n",
      11, "seams (node 1 used with vt 1 and vt 5) are not supported yet");
  // A node whose first point came from (x, y) and then a vt elsewhere is a seam too.
  expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 9 9\nvt 1.5 0\nvt 0 1\nf 1 2 3\nf 2/2 4/1 3/3\n", 9,
               "seams (node 2 used with the point made from its x, y at line 8 and vt 2)");
}

TEST(ObjArcsim, VertWithTwoNodesIsRejected) {
  expect_error("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\nf 2/2 4/1 3/3\n", 9,
               "vt 1 is used with two vertices (1 and 4)");
}

TEST(ObjArcsim, BadIndicesAreRejected) {
  expect_error(std::string(kTri) + "f 1 2 -1\n", 4, "negative (relative) OBJ indices are not supported");
  expect_error(std::string(kTri) + "vt 0 0\nf 1/-1 2 3\n", 5, "negative");
  expect_error(std::string(kTri) + "f 1 2 4\n", 4, "vertex index 4 out of range");
  expect_error(std::string(kTri) + "f 0 1 2\n", 4, "vertex index 0 out of range");
  expect_error(std::string(kTri) + "vt 0 0\nf 1/2 2 3\n", 5, "texture coordinate index 2 out of range");
  expect_error(std::string(kTri) + "f 1 2 x\n", 4, "malformed vertex index 'x'");
  expect_error(std::string(kTri) + "f 1 2\n", 4, "fewer than 3");
  expect_error(std::string(kTri) + "f 1 2 2\n", 4, "uses vertex 2 twice");
  expect_error(std::string(kTri) + "e 1 4\n", 4, "vertex index 4 out of range");
  expect_error(std::string(kTri) + "e 1 -2\n", 4, "negative");
}

TEST(ObjArcsim, UnusedVtIsRejected) {
  expect_error(std::string(kTri) + "vt 0 0\nvt 1 0\nvt 0 1\nvt 7 7\nf 1/1 2/2 3/3\n", 7, "vt 4 is used by no face");
  // Without material coordinates vt does not matter.
  EXPECT_NO_THROW(parse(std::string(kTri) + "vt 7 7\nf 1 2 3\n", nullptr, arcsim(false)));
}

TEST(ObjArcsim, WorldDegenerateTriangleIsRejected) {
  expect_error("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 4\nf 1 2 3\n", 6,
               "face 2 is degenerate in world space: vertices 1, 2, 3 are collinear");
  expect_error("v 0 0 0\nv 0 0 0\nv 0 1 0\nf 1 2 3\n", 4, "face 1 is degenerate", arcsim(false));
  // A quad with three collinear corners: every fan has a collinear triangle except the one
  // rooted at the middle corner, which ARCSim picks, so it is fine.
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 1 1 0\nf 1 2 3 4\n");
  EXPECT_EQ(s.tris[0], (Tri{1, 2, 3}));
  EXPECT_EQ(s.tris[1], (Tri{1, 3, 0}));
  // Four collinear corners: every fan is degenerate.
  expect_error("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3 4\n", 5, "face 1 (a 4-corner polygon) is degenerate");
}

TEST(ObjArcsim, LastElementLinesNeedTheirElement) {
  expect_error("vl 1\n", 1, "'vl' before any texture coordinate");
  expect_error("ny 0 0 0\n", 1, "'ny' before any vertex");
  expect_error("nv 0 0 0\n", 1, "'nv' before any vertex");
  expect_error("vv 0 0 0\n", 1, "'vv' before any vertex");
  expect_error("nl 1\n", 1, "'nl' before any vertex");
  for (const char* kw : {"ea 0", "ed 0", "el 1"})
    expect_error(std::string(kTri) + kw + "\n", 4, std::string("'") + std::string(kw).substr(0, 2) + "' before any edge");
  for (const char* kw : {"tl 0", "fl 0", "ts 0 0 0 0", "fs 0 0 0 0", "td 0", "fd 0"})
    expect_error(std::string(kTri) + kw + "\n", 4, std::string("'") + std::string(kw).substr(0, 2) + "' before any face");
}

TEST(ObjArcsim, LinesAfterImplicitElementsAreRejected) {
  // The face made edges of its own: ARCSim's "last edge" is one of them, not the `e` line's.
  expect_error(std::string(kTri) + "e 1 2\nf 1 2 3\nea 0.5\n", 6, "'ea' after the face at line 5 created new edges");
  // A face that only reuses edges leaves the last `e` edge the last edge.
  ObjExtras ex;
  parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\ne 2 4\nel 5\nf 2 4 3\nf 3 2 4\n", &ex, arcsim(false));
  EXPECT_EQ(ex.edges.at(0).label, 5);
  // The face made a material point from (x, y): ARCSim's "last vert" is that point.
  expect_error(std::string(kTri) + "vt 0 0\nf 1/1 2 3\nvl 2\n", 6, "'vl' after the face at line 5 made a material point");
}

TEST(ObjArcsim, DuplicateEdgeIsRejected) {
  expect_error(std::string(kTri) + "e 1 2\ne 2 1\n", 5, "duplicate edge 2-1: already made by the 'e' line at line 4");
  expect_error(std::string(kTri) + "f 1 2 3\ne 3 1\n", 5, "duplicate edge 3-1: already made by the face at line 4");
  expect_error(std::string(kTri) + "e 2 2\n", 4, "edge from vertex 2 to itself");
}

TEST(ObjArcsim, MalformedLinesAreRejected) {
  expect_error("v 0 0\n", 1, "expected 'v x y z'");
  expect_error("v 0 0 nan\n", 1, "non-finite");
  expect_error("vt 0\n", 1, "expected 'vt u v'");
  expect_error("v 0 0 0\nny 1 2\n", 2, "expected 'ny x y z'");
  expect_error("v 0 0 0\nnl 1.5\n", 2, "malformed integer '1.5'");
  expect_error(std::string(kTri) + "e 1\n", 4, "expected 'e i j'");
  expect_error(std::string(kTri) + "f 1 2 3\nts 1 2 3\n", 5, "expected 'ts S00 S01 S10 S11'");
  expect_error(std::string(kTri) + "f 1 2 3\ntl -1\n", 5, "negative face label");
  expect_error(std::string(kTri) + "f 1 2 3\ntd x\n", 5, "malformed number 'x'");
  expect_error("", 0, "empty");
  expect_error(kTri, 0, "no faces");
}

TEST(ObjArcsim, ClockwiseMaterialFaceIsNamedByValidation) {
  TriangleSoup s = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 3 2\n");  // clockwise in (x, y)
  auto vs = validate_soup(s);
  bool named = false;
  for (const auto& v : vs) named |= v.kind == "inverted_material_triangle" && v.where == "face 0 (a.obj:4)";
  EXPECT_TRUE(named) << format_violations(vs);
}

TEST(ObjArcsim, ObstacleReadsWorldOnly) {
  // A seam, an unused vt and a vt shared by two nodes do not matter without material space.
  ObjExtras ex;
  TriangleSoup s = parse(
      "v 0 0 0\nnl 1\nv 1 0 0\nv 3 1 0\nv 0 1 0\nvt 0 0\nvt 5 5\nvt 7 7\n"
      "f 1/1 2/1 3/2 4/2\ntl 3\n",
      &ex, arcsim(false));
  EXPECT_TRUE(s.u.empty());
  EXPECT_EQ(s.tris.size(), 2u);
  EXPECT_EQ(s.tris[0], (Tri{1, 2, 3}));
  EXPECT_EQ(ex.node_label[0], 1);
  EXPECT_EQ(ex.vert_label, (std::vector<int>{0, 0, 0, 0}));
  EXPECT_EQ(ex.face_label, (std::vector<int>{0, 3}));
  // Still strict about the lines themselves.
  expect_error(std::string(kTri) + "f 1 2 3\nwhat\n", 5, "unknown OBJ statement", arcsim(false));
}

TEST(ObjArcsim, SoupKeepsVOrderAndBuildsACloth) {
  // A 2x1 strip given as one quad and two triangles, read from a file with read_obj_soup.
  std::string dir = loom::test::temp_dir();
  std::string path = loom::test::write_text(dir, "strip.obj",
                                            "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 0 1 0\n"
                                            "f 1 2 5 6\nf 2 3 4\nf 2 4 5\n");
  ObjExtras ex;
  TriangleSoup s = read_obj_soup(path, arcsim(), &ex);
  ASSERT_EQ(s.x.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(s.u[i], s.x[i].head<2>()) << i;
  EXPECT_EQ(s.x[3], Eigen::Vector3d(2, 1, 0));
  EXPECT_EQ(s.tris.size(), 4u);
  EXPECT_EQ(ex.face_label.size(), 4u);
  ClothMesh m = build_cloth_mesh(s);
  EXPECT_EQ(m.num_vertices(), 6u);
  EXPECT_EQ(m.num_faces(), 4u);
  EXPECT_THROW(read_obj_soup(dir + "/missing.obj", arcsim(), &ex), ParseError);
}

TEST(ObjArcsim, LoomDialectIsUnchanged) {
  // Polygons and mixed faces are still refused; extras come back with defaults.
  std::istringstream quad("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  EXPECT_THROW(parse_obj(quad, "q.obj"), ParseError);
  std::istringstream arc("v 0 0 0\nnl 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_THROW(parse_obj(arc, "n.obj"), ParseError);
  std::istringstream rel("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");  // relative indices stay legal
  ObjExtras ex;
  TriangleSoup s = parse_obj(rel, "r.obj", ObjReadOptions{}, &ex);
  EXPECT_EQ(s.tris[0], (Tri{0, 1, 2}));
  EXPECT_EQ(ex.node_label.size(), 3u);
  EXPECT_EQ(ex.node_plastic, s.x);
  EXPECT_EQ(ex.face_label, (std::vector<int>{0}));
  EXPECT_TRUE(ex.edges.empty());
}
