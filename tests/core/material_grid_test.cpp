// core::MaterialGrid: material point location over flat arrays.
#include <gtest/gtest.h>

#include <random>

#include "loom/core/material_grid.hpp"
#include "test_support.hpp"

namespace loom::core {
namespace {

// A unit square of n x n cells, two triangles each, counter-clockwise.
void square(int n, MatX2& u, MatX3i& f) {
  u.resize((n + 1) * (n + 1), 2);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) u.row(j * (n + 1) + i) << double(i) / n, double(j) / n;
  f.resize(2 * n * n, 3);
  for (int j = 0, k = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      f.row(k++) << a, b, d;
      f.row(k++) << a, d, c;
    }
}

TEST(MaterialGrid, FindsTheContainingTriangleOfRandomPoints) {
  MatX2 u;
  MatX3i f;
  square(7, u, f);
  const MaterialGrid grid(u, f);
  const auto seed = loom::test::test_seed(11);
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(0, 1);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d p(coord(rng), coord(rng));
    Eigen::Vector3d w;
    const int face = grid.best_in_cell(p, w);
    ASSERT_GE(face, 0);
    EXPECT_GE(w.minCoeff(), -1e-12) << "point " << p.transpose() << " face " << face;
    EXPECT_NEAR(w.sum(), 1.0, 1e-12);
    const Eigen::Vector2d back = w[0] * u.row(f(face, 0)).transpose() + w[1] * u.row(f(face, 1)).transpose() +
                                 w[2] * u.row(f(face, 2)).transpose();
    EXPECT_LT((back - p).norm(), 1e-12);
    double d2 = 1;
    grid.closest(face, p, d2);
    EXPECT_EQ(d2, 0.0);
  }
}

TEST(MaterialGrid, OutsidePointsGetTheClosestPointOfATriangle) {
  MatX2 u;
  MatX3i f;
  square(2, u, f);
  const MaterialGrid grid(u, f);
  double d2 = 0;
  // (1.5, 0.25) is 0.5 right of the edge x = 1 of triangle 2 (vertices (0.5,0),(1,0),(1,0.5)).
  const Eigen::Vector3d b = grid.closest(2, Eigen::Vector2d(1.5, 0.25), d2);
  EXPECT_NEAR(d2, 0.25, 1e-15);
  EXPECT_NEAR(b.sum(), 1.0, 1e-15);
  EXPECT_FALSE(grid.candidates(Eigen::Vector2d(1.5, 0.25)).empty()) << "outside points use the nearest cell";
}

TEST(MaterialGrid, EmptyAndDegenerateInputs) {
  MatX2 u(0, 2);
  MatX3i f(0, 3);
  const MaterialGrid empty(u, f);
  EXPECT_TRUE(empty.empty());
  EXPECT_TRUE(empty.candidates(Eigen::Vector2d(0, 0)).empty());
  Eigen::Vector3d w;
  EXPECT_EQ(empty.best_in_cell(Eigen::Vector2d(0, 0), w), -1);
  MatX2 line(3, 2);
  line << 0, 0, 1, 0, 2, 0;  // a triangle of zero area
  MatX3i one(1, 3);
  one << 0, 1, 2;
  const MaterialGrid flat(line, one);
  EXPECT_FALSE(flat.barycentric(0, Eigen::Vector2d(1, 0), w));
  EXPECT_EQ(flat.best_in_cell(Eigen::Vector2d(1, 0), w), -1);
}

}  // namespace
}  // namespace loom::core
