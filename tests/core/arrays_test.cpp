// Array export for physics and import back: shapes, index maps, hinges, flags, round trips.
#include <gtest/gtest.h>

#include <CGAL/boost/graph/Euler_operations.h>

#include <random>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/export.hpp"
#include "loom/core/sheet.hpp"
#include "test_support.hpp"

using namespace loom::core;

TEST(Arrays, ShapesHingesAndFlags) {
  SheetSpec s;
  s.nx = 3;
  s.ny = 2;
  ClothMesh m = build_cloth_mesh(make_sheet(s));
  VertexId pin = *m.mesh().vertices().begin();
  m.set_pinned(pin, true);
  MeshArrays a = export_arrays(m);
  EXPECT_EQ(a.x.rows(), 12);
  EXPECT_EQ(a.u.rows(), 12);
  EXPECT_EQ(a.faces.rows(), 12);
  // Interior edges of a 3x2 grid with diagonals: E - boundary = 23 - 10 = 13.
  EXPECT_EQ(a.hinges.rows(), 13);
  int boundary = 0;
  for (auto b : a.boundary) boundary += b;
  EXPECT_EQ(boundary, 10);
  EXPECT_EQ(a.pinned[0], 1);
  for (int i = 1; i < 12; ++i) EXPECT_EQ(a.pinned[i], 0);
  // Each hinge: e0 -> e1 runs inside the face holding a, and the other face holds b.
  for (int h = 0; h < a.hinges.rows(); ++h) {
    auto has = [&](int f, int v) { return a.faces(f, 0) == v || a.faces(f, 1) == v || a.faces(f, 2) == v; };
    int fa = a.hinge_faces(h, 0), fb = a.hinge_faces(h, 1);
    EXPECT_TRUE(has(fa, a.hinges(h, 0)) && has(fa, a.hinges(h, 1)) && has(fa, a.hinges(h, 2)));
    EXPECT_TRUE(has(fb, a.hinges(h, 0)) && has(fb, a.hinges(h, 1)) && has(fb, a.hinges(h, 3)));
    // Counter-clockwise in u: a lies left of e0 -> e1, b right of it.
    auto cross = [&](int p) {
      Eigen::Vector2d e = a.u.row(a.hinges(h, 1)) - a.u.row(a.hinges(h, 0));
      Eigen::Vector2d d = a.u.row(p) - a.u.row(a.hinges(h, 0));
      return e.x() * d.y() - e.y() * d.x();
    };
    EXPECT_GT(cross(a.hinges(h, 2)), 0);
    EXPECT_LT(cross(a.hinges(h, 3)), 0);
  }
}

TEST(Arrays, RoundTripThroughIndexMapWithHoles) {
  const auto seed = loom::test::test_seed(7);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  ClothMesh m = build_cloth_mesh(make_sheet(SheetSpec{}));
  // Remove a vertex's worth of faces without garbage collection: the dense map must skip holes.
  CGAL::Euler::remove_face(m.mesh().halfedge(FaceId(0)), m.mesh());
  MeshArrays a = export_arrays(m);
  ASSERT_EQ(static_cast<std::size_t>(a.x.rows()), m.num_vertices());
  for (int i = 0; i < a.num_vertices(); ++i) {
    EXPECT_EQ(a.index.to_dense[a.index.to_mesh[i]], i);
    a.x.row(i) << U(rng), U(rng), U(rng);
    a.x0.row(i) << U(rng), U(rng), U(rng);
    a.v.row(i) << U(rng), U(rng), U(rng);
  }
  import_arrays(m, a);
  MeshArrays b = export_arrays(m);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.u, b.u);
}

TEST(Arrays, ImportAfterTopologyChangeIsRefused) {
  ClothMesh m = build_cloth_mesh(make_sheet(SheetSpec{}));
  MeshArrays a = export_arrays(m);
  m.add_vertex(Point2(5, 5), Point3(5, 5, 0));
  EXPECT_THROW(import_arrays(m, a), loom::Error);
}
