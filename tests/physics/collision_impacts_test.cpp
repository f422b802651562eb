// Impacts over a step: the broad phase loses no impact (equal to CCD over every primitive pair),
// and the impacts' times, weights and normals describe the contact.
#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <set>
#include <tuple>

#include "loom/physics/collision/impacts.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;

namespace {

Eigen::MatrixXi grid(int nx, int ny) { return loom::test::grid_faces(nx, ny); }

Eigen::MatrixXd sheet(int nx, int ny, double size, double z) {
  Eigen::MatrixXd x((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) x.row(j * (nx + 1) + i) << size * i / nx, size * j / ny, z;
  return x;
}

using Key = std::tuple<int, std::array<bool, 4>, std::array<int, 4>>;

std::set<Key> keys(const std::vector<col::Impact>& v) {
  std::set<Key> k;
  for (const auto& i : v) k.insert({int(i.kind), i.second_mesh, i.vertices});
  return k;
}

}  // namespace

TEST(CollisionImpacts, ClothThroughPlateEqualsAllPairsCcd) {
  const auto seed = loom::test::test_seed(31);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  // A cloth falling from z = 0.05 to about z = -0.05 through a static plate at z = 0 that covers
  // part of it.
  const int nx = 6, ny = 6;
  Eigen::MatrixXd x0 = sheet(nx, ny, 1.0, 0.05), x1 = x0;
  for (int v = 0; v < x1.rows(); ++v) x1.row(v) += Eigen::RowVector3d(0.02 * d(rng), 0.02 * d(rng), -0.1 + 0.02 * d(rng));
  const Eigen::MatrixXd y0 = sheet(2, 2, 0.6, 0.0) + Eigen::MatrixXd::Constant(9, 3, 0.0), y1 = y0;
  col::SweptMesh cloth(grid(nx, ny), int(x0.rows())), plate(grid(2, 2), 9);
  const auto found = col::impacts_between(cloth, x0, x1, plate, y0, y1);

  std::vector<col::Impact> brute;
  const auto& Fc = cloth.faces();
  const auto& Fp = plate.faces();
  auto row = [](const Eigen::MatrixXd& x, int i) { return Vector3d(x.row(i).transpose()); };
  for (int v = 0; v < x0.rows(); ++v)
    for (int f = 0; f < Fp.rows(); ++f)
      if (col::vertex_face_ccd(row(x0, v), row(y0, Fp(f, 0)), row(y0, Fp(f, 1)), row(y0, Fp(f, 2)), row(x1, v),
                               row(y1, Fp(f, 0)), row(y1, Fp(f, 1)), row(y1, Fp(f, 2))).hit)
        brute.push_back({col::Impact::Kind::VertexFace, {v, Fp(f, 0), Fp(f, 1), Fp(f, 2)}, {false, true, true, true}});
  for (int v = 0; v < y0.rows(); ++v)
    for (int f = 0; f < Fc.rows(); ++f)
      if (col::vertex_face_ccd(row(y0, v), row(x0, Fc(f, 0)), row(x0, Fc(f, 1)), row(x0, Fc(f, 2)), row(y1, v),
                               row(x1, Fc(f, 0)), row(x1, Fc(f, 1)), row(x1, Fc(f, 2))).hit)
        brute.push_back({col::Impact::Kind::VertexFace, {v, Fc(f, 0), Fc(f, 1), Fc(f, 2)}, {true, false, false, false}});
  for (const auto& p : cloth.edges())
    for (const auto& q : plate.edges())
      if (col::edge_edge_ccd(row(x0, p[0]), row(x0, p[1]), row(y0, q[0]), row(y0, q[1]), row(x1, p[0]), row(x1, p[1]),
                             row(y1, q[0]), row(y1, q[1])).hit)
        brute.push_back({col::Impact::Kind::EdgeEdge, {p[0], p[1], q[0], q[1]}, {false, false, true, true}});
  EXPECT_EQ(keys(found), keys(brute));
  EXPECT_GT(found.size(), 10u);

  for (const auto& i : found) {
    ASSERT_GE(i.toi, 0);
    ASSERT_LE(i.toi, 1);
    EXPECT_NEAR(i.normal.norm(), 1, 1e-12);
    EXPECT_NEAR(i.weights[0] + i.weights[1] + i.weights[2] + i.weights[3], 0, 1e-12);  // a difference of points
    if (i.kind == col::Impact::Kind::VertexFace && !i.second_mesh[0]) {
      // A cloth vertex hits the flat plate: normal along z, before it reaches z = 0.
      EXPECT_NEAR(std::abs(i.normal.z()), 1, 1e-12);
      EXPECT_GE(x0(i.vertices[0], 2) * (1 - i.toi) + x1(i.vertices[0], 2) * i.toi, -1e-9);
    }
  }
}

TEST(CollisionImpacts, SelfImpactsOfAFoldingSheetEqualAllPairsCcd) {
  const auto seed = loom::test::test_seed(32);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  const int nx = 8, ny = 3;
  // The right half is folded over the left, 0.02 above it, and pushed down through it.
  Eigen::MatrixXd x0 = sheet(nx, ny, 1.0, 0.0), x1;
  for (int v = 0; v < x0.rows(); ++v)
    if (x0(v, 0) > 0.5) x0(v, 0) = 1.0 - x0(v, 0) + 0.01 * d(rng), x0(v, 2) = 0.02;
  x1 = x0;
  for (int v = 0; v < x1.rows(); ++v)
    if (x0(v, 2) > 0) x1(v, 2) = -0.02 + 0.005 * d(rng);
  col::SweptMesh mesh(grid(nx, ny), int(x0.rows()));
  const auto found = col::self_impacts(mesh, x0, x1);
  std::vector<col::Impact> brute;
  const auto& F = mesh.faces();
  auto row = [](const Eigen::MatrixXd& x, int i) { return Vector3d(x.row(i).transpose()); };
  for (int v = 0; v < x0.rows(); ++v)
    for (int f = 0; f < F.rows(); ++f) {
      if (F(f, 0) == v || F(f, 1) == v || F(f, 2) == v) continue;
      if (col::vertex_face_ccd(row(x0, v), row(x0, F(f, 0)), row(x0, F(f, 1)), row(x0, F(f, 2)), row(x1, v),
                               row(x1, F(f, 0)), row(x1, F(f, 1)), row(x1, F(f, 2))).hit)
        brute.push_back({col::Impact::Kind::VertexFace, {v, F(f, 0), F(f, 1), F(f, 2)}, {}});
    }
  const auto& E = mesh.edges();
  for (std::size_t e = 0; e < E.size(); ++e)
    for (std::size_t g = e + 1; g < E.size(); ++g) {
      const auto& p = E[e];
      const auto& q = E[g];
      if (p[0] == q[0] || p[0] == q[1] || p[1] == q[0] || p[1] == q[1]) continue;
      if (col::edge_edge_ccd(row(x0, p[0]), row(x0, p[1]), row(x0, q[0]), row(x0, q[1]), row(x1, p[0]), row(x1, p[1]),
                             row(x1, q[0]), row(x1, q[1])).hit)
        brute.push_back({col::Impact::Kind::EdgeEdge, {p[0], p[1], q[0], q[1]}, {}});
    }
  EXPECT_EQ(keys(found), keys(brute));
  EXPECT_GT(found.size(), 10u);
}
