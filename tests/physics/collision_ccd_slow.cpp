// Slow CCD checks: on every benchmark query (tests/data/ccd-queries) the filtered run takes exactly the decisions
// of the exact-only run (same hit, time of impact and number of boxes), and many more random
// planted contacts are all found.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <random>

#include "loom/physics/collision/ccd_queries.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;

TEST(CollisionCcdSlow, FilterMatchesExactOnAllBenchmarkQueries) {
  const std::string root = loom::test::source_dir() + "/tests/data/ccd-queries";
  ASSERT_TRUE(std::filesystem::exists(root)) << root;
  col::CcdParams exact;
  exact.exact_only = true;
  long queries = 0, exact_signs = 0;
  for (const auto& f : col::find_query_files({root}))
    for (const auto& q : col::read_ccd_queries(f, col::query_kind_from_path(f))) {
      const auto a = col::run_query(q), b = col::run_query(q, exact);
      ASSERT_EQ(a.hit, b.hit) << f << ":" << q.line;
      ASSERT_EQ(a.toi, b.toi) << f << ":" << q.line;
      ASSERT_EQ(a.boxes, b.boxes) << f << ":" << q.line;
      if (q.collides) {
        ASSERT_TRUE(a.hit) << "false negative " << f << ":" << q.line;
      }
      ++queries, exact_signs += a.exact_signs;
    }
  std::cout << queries << " queries; the filter left " << exact_signs << " signs to exact arithmetic\n";
}

TEST(CollisionCcdSlow, ManyPlantedContactsAreFound) {
  const auto seed = loom::test::test_seed(99);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1, 1), param(0.02, 0.98);
  auto rv = [&] { return Vector3d(coord(rng), coord(rng), coord(rng)); };
  for (int trial = 0; trial < 5000; ++trial) {
    const double t = param(rng);
    // Vertex-face with the contact anywhere in the triangle (including near its edges).
    double u = param(rng), v = param(rng);
    if (u + v > 0.99) {
      const double shrink = 0.99 / (u + v);
      u *= shrink, v *= shrink;
    }
    Vector3d f0[2] = {rv(), rv()}, f1[2] = {rv(), rv()}, f2[2] = {rv(), rv()};
    auto at = [t](const Vector3d* x) { return ((1 - t) * x[0] + t * x[1]).eval(); };
    const Vector3d contact = (1 - u - v) * at(f0) + u * at(f1) + v * at(f2);
    const Vector3d p0 = rv(), p1 = (contact - (1 - t) * p0) / t;
    const auto r = col::vertex_face_ccd(p0, f0[0], f1[0], f2[0], p1, f0[1], f1[1], f2[1]);
    ASSERT_TRUE(r.hit) << "trial " << trial << " seed " << seed;
    ASSERT_LE(r.toi, t + 1e-9) << "trial " << trial << " seed " << seed;
  }
}
