// Broad phase: candidate pairs from the swept-box hierarchies equal a brute-force search over all
// primitive pairs, before and after refitting, within a mesh and between two meshes.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Pairs = std::vector<std::array<int, 2>>;

namespace {

// A crumpled nx x ny grid sheet (two triangles per cell) scattered in a unit cube.
struct Sheet {
  Eigen::MatrixXi faces;
  Eigen::MatrixXd x0, x1;
};

Sheet random_sheet(int nx, int ny, std::mt19937_64& rng, double jitter, double motion, double offset) {
  std::uniform_real_distribution<double> d(-1, 1);
  Sheet s;
  const int n = (nx + 1) * (ny + 1);
  s.x0.resize(n, 3), s.x1.resize(n, 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const int v = j * (nx + 1) + i;
      s.x0.row(v) << double(i) / nx + jitter * d(rng), double(j) / ny + jitter * d(rng), offset + jitter * d(rng);
      s.x1.row(v) = s.x0.row(v) + motion * Eigen::RowVector3d(d(rng), d(rng), d(rng));
    }
  s.faces.resize(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, e = c + 1;
      s.faces.row(f++) << a, b, e;
      s.faces.row(f++) << a, e, c;
    }
  return s;
}

bool shares(const std::array<int, 2>& e, const std::array<int, 2>& g) {
  return e[0] == g[0] || e[0] == g[1] || e[1] == g[0] || e[1] == g[1];
}

bool in_face(const Eigen::MatrixXi& faces, int f, int v) {
  return faces(f, 0) == v || faces(f, 1) == v || faces(f, 2) == v;
}

void check_self(const col::SweptMesh& m, const std::string& where) {
  Pairs vf, ee, ff;
  for (int v = 0; v < m.vertex_count(); ++v)
    for (int f = 0; f < m.faces().rows(); ++f)
      if (!in_face(m.faces(), f, v) && m.vertex_boxes()[v].overlaps(m.face_boxes()[f])) vf.push_back({v, f});
  const auto& edges = m.edges();
  for (std::size_t e = 0; e < edges.size(); ++e)
    for (std::size_t g = e + 1; g < edges.size(); ++g)
      if (!shares(edges[e], edges[g]) && m.edge_boxes()[e].overlaps(m.edge_boxes()[g]))
        ee.push_back({int(e), int(g)});
  for (int f = 0; f < m.faces().rows(); ++f)
    for (int g = f + 1; g < m.faces().rows(); ++g) {
      bool adjacent = false;
      for (int k = 0; k < 3; ++k) adjacent |= in_face(m.faces(), g, m.faces()(f, k));
      if (!adjacent && m.face_boxes()[f].overlaps(m.face_boxes()[g])) ff.push_back({f, g});
    }
  const auto found = col::self_candidate_pairs(m);
  EXPECT_EQ(found.vertex_face, vf) << where;
  EXPECT_EQ(found.edge_edge, ee) << where;
  EXPECT_TRUE(found.face_vertex.empty()) << where;
  EXPECT_EQ(col::self_face_pairs(m), ff) << where;
  EXPECT_FALSE(vf.empty() || ee.empty()) << where << ": configuration too sparse to test anything";
}

void check_between(const col::SweptMesh& a, const col::SweptMesh& b, const std::string& where) {
  Pairs vf, fv, ee, ff;
  for (int v = 0; v < a.vertex_count(); ++v)
    for (int f = 0; f < b.faces().rows(); ++f)
      if (a.vertex_boxes()[v].overlaps(b.face_boxes()[f])) vf.push_back({v, f});
  for (int f = 0; f < a.faces().rows(); ++f)
    for (int v = 0; v < b.vertex_count(); ++v)
      if (a.face_boxes()[f].overlaps(b.vertex_boxes()[v])) fv.push_back({f, v});
  for (std::size_t e = 0; e < a.edges().size(); ++e)
    for (std::size_t g = 0; g < b.edges().size(); ++g)
      if (a.edge_boxes()[e].overlaps(b.edge_boxes()[g])) ee.push_back({int(e), int(g)});
  for (int f = 0; f < a.faces().rows(); ++f)
    for (int g = 0; g < b.faces().rows(); ++g)
      if (a.face_boxes()[f].overlaps(b.face_boxes()[g])) ff.push_back({f, g});
  const auto found = col::candidate_pairs(a, b);
  EXPECT_EQ(found.vertex_face, vf) << where;
  EXPECT_EQ(found.face_vertex, fv) << where;
  EXPECT_EQ(found.edge_edge, ee) << where;
  EXPECT_EQ(col::face_pairs(a, b), ff) << where;
  EXPECT_FALSE(vf.empty() || fv.empty() || ee.empty()) << where << ": configuration too sparse";
}

}  // namespace

TEST(CollisionBvh, EdgesAreUniqueAndSorted) {
  Eigen::MatrixXi faces(2, 3);
  faces << 0, 1, 2, 2, 1, 3;
  const Pairs expected = {{0, 1}, {0, 2}, {1, 2}, {1, 3}, {2, 3}};
  EXPECT_EQ(col::mesh_edges(faces), expected);
}

TEST(CollisionBvh, SelfPairsEqualBruteForceAndSurviveRefit) {
  const auto seed = loom::test::test_seed(42);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 4; ++trial) {
    Sheet s = random_sheet(9 + trial, 7, rng, 0.3, 0.05, 0.0);
    col::SweptMesh mesh(s.faces, int(s.x0.rows()));
    mesh.update(s.x0, s.x1, 0.0);
    check_self(mesh, "trial " + std::to_string(trial) + " build, seed " + std::to_string(seed));
    // Move everything (the tree is kept, only refitted) and add a padding.
    const Sheet moved = random_sheet(9 + trial, 7, rng, 0.3, 0.05, 0.0);
    mesh.update(moved.x0, moved.x1, 0.02);
    check_self(mesh, "trial " + std::to_string(trial) + " refit, seed " + std::to_string(seed));
  }
}

TEST(CollisionBvh, PairsBetweenMeshesEqualBruteForce) {
  const auto seed = loom::test::test_seed(43);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 4; ++trial) {
    const Sheet cloth = random_sheet(8, 6 + trial, rng, 0.2, 0.05, 0.0);
    const Sheet body = random_sheet(5, 5, rng, 0.2, 0.0, 0.1);
    col::SweptMesh a(cloth.faces, int(cloth.x0.rows())), b(body.faces, int(body.x0.rows()));
    a.update(cloth.x0, cloth.x1, 0.01);
    b.update(body.x0, body.x1, 0.01);
    check_between(a, b, "trial " + std::to_string(trial) + ", seed " + std::to_string(seed));
  }
}

// SweptMesh's edge-face incidence against a brute-force count over the faces: on random grid
// sheets (one face at boundary edges, two inside) and on a fan of three triangles sharing one
// edge (not manifold).
TEST(CollisionBvh, EdgeFacesAreTheFacesContainingEachEdge) {
  const auto seed = loom::test::test_seed(21);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  Eigen::MatrixXi fan(3, 3);
  fan << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  std::vector<Eigen::MatrixXi> meshes = {fan};
  for (int k = 0; k < 3; ++k) {
    std::uniform_int_distribution<int> size(1, 9);
    meshes.push_back(random_sheet(size(rng), size(rng), rng, 0.1, 0, 0).faces);
  }
  for (const Eigen::MatrixXi& faces : meshes) {
    const col::SweptMesh m(faces, faces.maxCoeff() + 1);
    ASSERT_EQ(m.edge_face_start().size(), m.edges().size() + 1);
    for (std::size_t e = 0; e < m.edges().size(); ++e) {
      std::vector<int> expect;
      for (int f = 0; f < faces.rows(); ++f) {
        int shared = 0;
        for (int k = 0; k < 3; ++k) shared += faces(f, k) == m.edges()[e][0] || faces(f, k) == m.edges()[e][1];
        if (shared == 2) expect.push_back(f);
      }
      const std::vector<int> got(m.edge_faces().begin() + m.edge_face_start()[e], m.edge_faces().begin() + m.edge_face_start()[e + 1]);
      EXPECT_EQ(got, expect) << "edge " << e << " seed " << seed;
    }
  }
  const col::SweptMesh m(fan, 5);
  EXPECT_EQ(m.edge_face_start()[1] - m.edge_face_start()[0], 3) << "edge (0, 1) is in all three faces";
}

TEST(CollisionBvh, BadInputsThrow) {
  Eigen::MatrixXi faces(1, 3);
  faces << 0, 1, 5;
  EXPECT_THROW(col::SweptMesh(faces, 3), loom::Error);
  faces << 0, 1, 2;
  col::SweptMesh m(faces, 3);
  EXPECT_THROW(col::self_candidate_pairs(m), loom::Error);  // no positions yet
  EXPECT_THROW(m.update(Eigen::MatrixXd::Zero(4, 3), Eigen::MatrixXd::Zero(4, 3), 0), loom::Error);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(m.update(x, x, -1), loom::Error);
  x(1, 1) = std::nan("");
  EXPECT_THROW(m.update(x, x, 0), loom::Error);
}
