// Obstacle primitives are closed, outward-facing, and enclose the expected volume.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>

#include "loom/core/primitives.hpp"

using namespace loom::core;

namespace {
// Signed volume by the divergence theorem: positive for outward-facing closed meshes.
double volume(const TriangleSoup& s) {
  double v = 0;
  for (const auto& t : s.tris) v += s.x[t[0]].dot(s.x[t[1]].cross(s.x[t[2]])) / 6.0;
  return v;
}
// Every directed edge appears once and its reverse once: closed and consistently oriented.
bool closed_and_oriented(const TriangleSoup& s) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : s.tris)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : directed)
    if (n != 1 || directed.count({e.second, e.first}) != 1) return false;
  return true;
}
}  // namespace

TEST(Primitives, SphereIsClosedOutwardAndNearlyRound) {
  TriangleSoup s = make_sphere(0.5, 24, 48);
  EXPECT_TRUE(closed_and_oriented(s));
  double exact = 4.0 / 3.0 * M_PI * 0.125;
  EXPECT_GT(volume(s), 0.98 * exact);
  EXPECT_LT(volume(s), exact);  // inscribed polyhedron
  for (const auto& p : s.x) EXPECT_NEAR(p.norm(), 0.5, 1e-12);
}

TEST(Primitives, BoxIsClosedOutwardWithExactVolume) {
  TriangleSoup b = make_box(Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(closed_and_oriented(b));
  EXPECT_NEAR(volume(b), 6.0, 1e-12);
}

TEST(Primitives, BadArgumentsThrow) {
  EXPECT_ANY_THROW(make_sphere(-1, 4, 4));
  EXPECT_ANY_THROW(make_sphere(1, 1, 4));
  EXPECT_ANY_THROW(make_box(Eigen::Vector3d(1, 0, 1)));
}
