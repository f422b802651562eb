// Several cloths in one collision response (issue 14): group_cloths concatenates the cloths'
// arrays and scatter_motion writes the response back; with `cloth_of`, impact zones find and
// resolve impacts between different cloths even without self collisions, which then still
// govern the pairs within one cloth; bad inputs are refused with a clear error.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <limits>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/core/sheet.hpp"
#include "loom/physics/cloth_group.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"
#include "loom/physics/response/impact_zones.hpp"
#include "loom/physics/soup_arrays.hpp"
#include "loom/physics/state.hpp"

using namespace loom;
using namespace loom::physics;
using namespace loom::physics::response;

namespace {

State sheet_state(int nx, double size, const Eigen::Vector3d& offset) {
  core::SheetSpec spec;
  spec.nx = spec.ny = nx;
  spec.width = spec.height = size;
  core::MeshArrays a = arrays_from_soup(core::make_sheet(spec));
  for (int i = 0; i < a.x.rows(); ++i) a.x.row(i) += offset.transpose();
  a.x0 = a.x;
  return build_state(a, Material{});
}

int crossings(const State& a, const State& b) {
  collision::SweptMesh ma(Eigen::MatrixXi(a.faces), a.num_vertices()), mb(Eigen::MatrixXi(b.faces), b.num_vertices());
  return static_cast<int>(
      collision::intersecting_face_pairs(ma, Eigen::MatrixXd(a.x), mb, Eigen::MatrixXd(b.x)).size());
}

// The height of sheet a (a height field) under the point p's (x, y): -infinity off the sheet.
double height_under(const State& a, const Eigen::Vector3d& p) {
  for (int f = 0; f < a.num_faces(); ++f) {
    Eigen::Matrix3d m;
    for (int k = 0; k < 3; ++k) m.col(k) << a.x(a.faces(f, k), 0), a.x(a.faces(f, k), 1), 1.0;
    const Eigen::Vector3d w = m.colPivHouseholderQr().solve(Eigen::Vector3d(p.x(), p.y(), 1.0));
    if (w.minCoeff() >= 0) return w[0] * a.x(a.faces(f, 0), 2) + w[1] * a.x(a.faces(f, 1), 2) + w[2] * a.x(a.faces(f, 2), 2);
  }
  return -std::numeric_limits<double>::infinity();
}

template <class F>
void expect_error(F&& f, const std::string& part) {
  try {
    f();
    FAIL() << "expected an error containing '" << part << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

// Sheet B falls from 1 cm above sheet A (at rest at z = 0) to 3 cm below it in one step.
struct Falling {
  State a = sheet_state(4, 0.2, Eigen::Vector3d(-0.1, -0.1, 0.0));
  State b = sheet_state(3, 0.12, Eigen::Vector3d(-0.06, -0.06, 0.01));
  double dt = 0.005;
  Falling() {
    a.v.setZero();
    b.v.setZero();
    b.v.col(2).setConstant(-0.04 / dt);
    b.x = b.x0 + dt * b.v;
  }
};

}  // namespace

TEST(ClothGroup, ConcatenatesInClothOrderAndScattersTheMotionBack) {
  State a = sheet_state(2, 1.0, Eigen::Vector3d::Zero()), b = sheet_state(3, 0.5, Eigen::Vector3d(0, 0, 1));
  b.pinned[4] = 1;
  const ClothGroup g = group_cloths({&a, &b});
  ASSERT_EQ(g.num_cloths(), 2);
  EXPECT_EQ(g.offset, (std::vector<int>{0, a.num_vertices(), a.num_vertices() + b.num_vertices()}));
  EXPECT_EQ(g.face_offset, (std::vector<int>{0, a.num_faces(), a.num_faces() + b.num_faces()}));
  const int na = a.num_vertices();
  for (int i = 0; i < b.num_vertices(); ++i) {
    EXPECT_EQ(g.cloth_of[na + i], 1);
    EXPECT_TRUE(g.merged.x.row(na + i) == b.x.row(i));
    EXPECT_EQ(g.merged.mass[na + i], b.mass[i]);
    EXPECT_EQ(g.merged.pinned[na + i], b.pinned[i]);
  }
  for (int f = 0; f < b.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(g.merged.faces(a.num_faces() + f, k), b.faces(f, k) + na);
  EXPECT_EQ(g.locate(na + 2), std::make_pair(1, 2));
  EXPECT_EQ(g.locate(1), std::make_pair(0, 1));
  EXPECT_EQ(g.locate(na + b.num_vertices()), std::make_pair(-1, -1));
  EXPECT_EQ(g.locate(-1), std::make_pair(-1, -1));
  EXPECT_EQ(g.locate_face(a.num_faces()), std::make_pair(1, 0));

  ClothGroup moved = g;
  moved.merged.x.array() += 0.25;
  moved.merged.v.array() += 2.0;
  scatter_motion(moved, {&a, &b});
  EXPECT_TRUE(b.x == (g.merged.x.bottomRows(b.num_vertices()).array() + 0.25).matrix());
  EXPECT_TRUE(a.v == (g.merged.v.topRows(na).array() + 2.0).matrix());
  EXPECT_TRUE(b.x0 == g.merged.x0.bottomRows(b.num_vertices())) << "start-of-step positions stay";
}

TEST(ClothGroup, BadInputsAreRefused) {
  State a = sheet_state(2, 1.0, Eigen::Vector3d::Zero()), b = sheet_state(2, 1.0, Eigen::Vector3d::Zero());
  expect_error([] { group_cloths({}); }, "no cloth");
  State broken = a;
  broken.mass.resize(1);
  expect_error([&] { group_cloths({&a, &broken}); }, "cloth 1 does not have one row");
  const ClothGroup g = group_cloths({&a, &b});
  expect_error([&] { scatter_motion(g, {&a}); }, "1 cloths for a group of 2");
  State smaller = sheet_state(1, 1.0, Eigen::Vector3d::Zero());
  expect_error([&] { scatter_motion(g, {&a, &smaller}); }, "cloth 1 has 4 vertices, the group 9");
  Falling s;
  ClothGroup h = group_cloths({&s.a, &s.b});
  std::vector<int> wrong(3, 0);
  expect_error([&] { find_impacts(h.merged.x0, h.merged.x, h.merged.faces, {}, false, {}, nullptr, nullptr, &wrong); },
               "3 cloth_of entries");
}

// Without self collisions, the impacts between the two cloths are found only with cloth_of, and
// the zones solve them: the sheets end apart, both sides free to move.
TEST(ClothGroup, ImpactsBetweenClothsAreResolvedWithoutSelfCollisions) {
  Falling s;
  ASSERT_LT(s.b.x.col(2).maxCoeff(), s.a.x.col(2).minCoeff()) << "the prediction passes B through A";
  ClothGroup g = group_cloths({&s.a, &s.b});
  const State& m = g.merged;
  EXPECT_TRUE(find_impacts(m.x0, m.x, m.faces, {}, false, {}).empty()) << "no cloth_of, no self collisions";
  const std::vector<Impact> found = find_impacts(m.x0, m.x, m.faces, {}, false, {}, nullptr, nullptr, &g.cloth_of);
  ASSERT_FALSE(found.empty());
  for (const Impact& im : found) {
    EXPECT_TRUE(im.self);
    bool two = false;
    for (int k = 1; k < 4; ++k) two |= g.cloth_of[im.cloth[k]] != g.cloth_of[im.cloth[0]];
    EXPECT_TRUE(two) << "an impact within one cloth was found without self collisions";
  }
  CollisionParams cp;
  cp.self_collisions = false;
  const ImpactZoneReport r =
      resolve_impacts(g.merged, {}, s.dt, cp, ConstraintSolverParams{}, collision::CcdParams{}, nullptr, &g.cloth_of);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.between_impacts, 0);
  EXPECT_EQ(r.between_impacts, r.self_impacts);
  scatter_motion(g, {&s.a, &s.b});
  EXPECT_EQ(crossings(s.a, s.b), 0);
  for (int i = 0; i < s.b.num_vertices(); ++i) {
    const Eigen::Vector3d p = s.b.x.row(i).transpose();
    EXPECT_GT(p.z(), height_under(s.a, p)) << "B's vertex " << i << " went below A";
  }
  EXPECT_LT(s.a.x.col(2).minCoeff(), 0.0) << "A, free, was pushed down too";
}

// The same crossing inside one cloth (cloth_of all zero) is found only with self collisions.
TEST(ClothGroup, PairsWithinOneClothFollowSelfCollisions) {
  Falling s;
  ClothGroup g = group_cloths({&s.a, &s.b});
  std::fill(g.cloth_of.begin(), g.cloth_of.end(), 0);
  const State& m = g.merged;
  EXPECT_TRUE(find_impacts(m.x0, m.x, m.faces, {}, false, {}, nullptr, nullptr, &g.cloth_of).empty());
  const auto with_self = find_impacts(m.x0, m.x, m.faces, {}, true, {}, nullptr, nullptr, &g.cloth_of);
  const auto without_group = find_impacts(m.x0, m.x, m.faces, {}, true, {});
  EXPECT_FALSE(with_self.empty());
  EXPECT_EQ(with_self.size(), without_group.size()) << "self collisions find every pair, cloth_of or not";
}
