// The mesh obstacle query finds the nearest surface point, like a brute-force search.
#include <gtest/gtest.h>

#include <random>

#include "loom/core/primitives.hpp"
#include "loom/experiments/sim/mesh_obstacle_query.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "test_support.hpp"

using namespace loom;

TEST(MeshObstacleQuery, MatchesBruteForceOnASphere) {
  core::TriangleSoup s = core::make_sphere(0.5, 10, 20);
  core::MatX3 x(static_cast<int>(s.x.size()), 3);
  for (int i = 0; i < x.rows(); ++i) x.row(i) = s.x[i].transpose();
  core::MatX3i f(static_cast<int>(s.tris.size()), 3);
  for (int i = 0; i < f.rows(); ++i) f.row(i) << s.tris[i][0], s.tris[i][1], s.tris[i][2];
  experiments::MeshObstacleQuery q(x, f);
  const auto seed = test::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  int found = 0;
  for (int t = 0; t < 200; ++t) {
    Eigen::Vector3d p(U(rng), U(rng), U(rng));
    double brute = INFINITY;
    for (int i = 0; i < f.rows(); ++i) {
      Eigen::Vector3d a = x.row(f(i, 0)).transpose(), b = x.row(f(i, 1)).transpose(), c = x.row(f(i, 2)).transpose();
      Eigen::Vector3d w = physics::collision::closest_point_triangle(p, a, b, c);
      brute = std::min(brute, (w[0] * a + w[1] * b + w[2] * c - p).norm());
    }
    auto r = q.nearest_point(p, 0.2);
    if (brute <= 0.2) {
      ASSERT_TRUE(r.has_value()) << "point " << t;
      EXPECT_NEAR((*r - p).norm(), brute, 1e-12);
      ++found;
    } else {
      EXPECT_FALSE(r.has_value()) << "point " << t;
    }
  }
  EXPECT_GT(found, 20);
  // Far from the sphere: nothing within reach.
  EXPECT_FALSE(q.nearest_point(Eigen::Vector3d(3, 0, 0), 0.2).has_value());
}
