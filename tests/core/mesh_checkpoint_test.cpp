// The exact mesh image of checkpoints (core/mesh_checkpoint.hpp): a mesh read back has the same
// element indices, links and attributes bit for bit, removed elements are compacted first, and
// damaged images are refused with a named error.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/mesh_checkpoint.hpp"
#include "loom/core/sheet.hpp"
#include "loom/core/soup.hpp"

#include <CGAL/boost/graph/Euler_operations.h>
#include <cstring>
#include "test_support.hpp"

using namespace loom::core;

namespace {

// Every link and attribute of two meshes, in index order.
void expect_identical(const ClothMesh& a, const ClothMesh& b) {
  const Mesh& ma = a.mesh();
  const Mesh& mb = b.mesh();
  ASSERT_EQ(ma.num_vertices(), mb.num_vertices());
  ASSERT_EQ(ma.num_halfedges(), mb.num_halfedges());
  ASSERT_EQ(ma.num_faces(), mb.num_faces());
  for (std::size_t i = 0; i < ma.num_vertices(); ++i) {
    const VertexId v(static_cast<std::uint32_t>(i));
    EXPECT_EQ(ma.halfedge(v), mb.halfedge(v)) << "vertex " << i;
    EXPECT_TRUE(a.x(v) == b.x(v) && a.x0(v) == b.x0(v) && a.u(v) == b.u(v) && a.velocity(v) == b.velocity(v)) << i;
    EXPECT_EQ(a.pinned(v), b.pinned(v));
    EXPECT_EQ(a.preserved(v), b.preserved(v));
    EXPECT_TRUE(a.sizing(v) == b.sizing(v));
    EXPECT_EQ(a.node(v), b.node(v)) << "vertex " << i;
    if (a.node(v) >= 0) {
      EXPECT_EQ(a.node_vertices(a.node(v)).size(), b.node_vertices(b.node(v)).size());
    }
  }
  for (std::size_t i = 0; i < ma.num_halfedges(); ++i) {
    const HalfedgeId h(static_cast<std::uint32_t>(i));
    EXPECT_EQ(ma.target(h), mb.target(h));
    EXPECT_EQ(ma.next(h), mb.next(h));
    EXPECT_EQ(ma.prev(h), mb.prev(h));
    EXPECT_EQ(ma.face(h), mb.face(h));
    EXPECT_EQ(a.seam(h), b.seam(h)) << "halfedge " << i;
  }
  for (std::size_t i = 0; i < ma.num_faces(); ++i) {
    const FaceId f(static_cast<std::uint32_t>(i));
    EXPECT_EQ(ma.halfedge(f), mb.halfedge(f));
    EXPECT_TRUE(a.face_sizing(f) == b.face_sizing(f));
  }
}

ClothMesh random_attributes_sheet(std::uint64_t seed) {
  SheetSpec spec;
  spec.nx = 7, spec.ny = 5;
  ClothMesh m = build_cloth_mesh(make_sheet(spec));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  for (VertexId v : m.mesh().vertices()) {
    m.x(v) = Point3(d(rng), d(rng), d(rng));
    m.x0(v) = Point3(d(rng), d(rng), d(rng));
    m.velocity(v) = Vector3(d(rng), d(rng), 1e-300 * d(rng));
    m.set_pinned(v, rng() % 2);
    m.set_preserved(v, rng() % 3 == 0);
    m.sizing(v) << d(rng), d(rng), d(rng), d(rng);
  }
  for (FaceId f : m.mesh().faces()) m.face_sizing(f) << d(rng), d(rng), d(rng), d(rng);
  return m;
}

}  // namespace

TEST(MeshImage, RoundTripsBitForBit) {
  const std::uint64_t seed = loom::test::test_seed(7);
  SCOPED_TRACE("seed " + std::to_string(seed));
  ClothMesh m = random_attributes_sheet(seed);
  std::stringstream ss;
  EXPECT_FALSE(write_mesh_image(m, ss)) << "a compact mesh is not changed";
  ClothMesh back;
  read_mesh_image(ss, back, "image");
  expect_identical(m, back);
  // A second image of the copy is byte-identical to the first.
  std::stringstream again;
  write_mesh_image(back, again);
  std::stringstream first;
  write_mesh_image(m, first);
  EXPECT_EQ(first.str(), again.str());
  // Without seams the image is the format before seams (LMM1), byte for byte.
  EXPECT_EQ(first.str().substr(0, 4), std::string("1MML"));
}

TEST(MeshImage, CompactsRemovedElementsFirst) {
  ClothMesh m = random_attributes_sheet(loom::test::test_seed(8));
  // Remove one boundary face: its elements become garbage.
  Mesh& mesh = m.mesh();
  for (HalfedgeId h : mesh.halfedges())
    if (mesh.is_border(mesh.opposite(h))) {
      CGAL::Euler::remove_face(h, mesh);
      break;
    }
  ASSERT_TRUE(mesh.has_garbage());
  std::stringstream ss;
  EXPECT_TRUE(write_mesh_image(m, ss));
  EXPECT_FALSE(mesh.has_garbage());
  ClothMesh back;
  read_mesh_image(ss, back, "image");
  expect_identical(m, back);
}

TEST(MeshImage, DamagedImagesAreRefusedWithTheirSource) {
  ClothMesh m = random_attributes_sheet(loom::test::test_seed(9));
  std::stringstream ss;
  write_mesh_image(m, ss);
  const std::string bytes = ss.str();
  auto error_of = [](const std::string& data) {
    std::istringstream in(data);
    ClothMesh back;
    try {
      read_mesh_image(in, back, "ck.bin");
    } catch (const loom::ParseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(bytes.substr(0, bytes.size() - 3)).find("ck.bin: mesh image truncated"), std::string::npos);
  EXPECT_NE(error_of("garbage that is long enough to hold a header").find("bad magic number"), std::string::npos);
  // A vertex's halfedge index beyond the halfedges.
  std::string bad = bytes;
  const std::uint32_t huge = 0x7fffffff;
  std::memcpy(&bad[16], &huge, sizeof huge);
  EXPECT_NE(error_of(bad).find("vertex halfedge 2147483647 out of range"), std::string::npos) << error_of(bad);
}

// A seamed mesh (two squares sewn along one edge): nodes and sewn flags come back, and the
// node index with them.
TEST(MeshImage, SeamsRoundTrip) {
  TriangleSoup s;
  s.x = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}};
  s.u = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {3, 0}, {4, 0}, {4, 1}, {3, 1}};
  s.node = {0, 1, 2, 3, 1, 5, 6, 2};
  s.tris = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  ClothMesh m = build_cloth_mesh(s);
  ASSERT_TRUE(m.has_seams());
  std::stringstream ss;
  write_mesh_image(m, ss);
  ClothMesh back;
  read_mesh_image(ss, back, "image");
  expect_identical(m, back);
  int sewn = 0;
  for (HalfedgeId h : back.mesh().halfedges()) sewn += back.seam(h) && back.seam_partner(h) != HalfedgeId();
  EXPECT_EQ(sewn, 2);
}
