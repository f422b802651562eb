// Separation after remeshing (METHOD.md §3): intersecting face pairs with obstacles and within the
// cloth are separated by δ on the correct side, the pre-remesh lookup decides cloth-cloth sides,
// pinned vertices never move, and bad inputs are refused with a clear error.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"
#include "loom/physics/response/separation.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::physics;
using namespace loom::physics::response;
using Vec3 = Eigen::Vector3d;

namespace {

// The closed, outward-facing box [c - h, c + h].
SeparationObstacle box(const Vec3& c, const Vec3& h) {
  SeparationObstacle o;
  o.x.resize(8, 3);
  for (int i = 0; i < 8; ++i)
    o.x.row(i) = (c + Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z())).transpose();
  o.faces.resize(12, 3);
  o.faces << 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5;
  return o;
}

struct Cloth {
  core::MatX3 x;
  core::MatX2 u;
  core::MatX3i faces;
  Eigen::VectorXd mass;
  std::vector<std::uint8_t> pinned;
  SeparationCloth view() { return {&x, &u, &faces, &mass, &pinned}; }
};

Cloth cloth_of(const core::MatX3& x, const core::MatX3i& faces) {
  Cloth c;
  c.x = x;
  c.faces = faces;
  c.u = x.leftCols<2>();
  c.mass = Eigen::VectorXd::Ones(x.rows());
  c.pinned.assign(x.rows(), 0);
  return c;
}

int obstacle_pairs(const Cloth& c, const SeparationObstacle& o) {
  collision::SweptMesh cm(Eigen::MatrixXi(c.faces), static_cast<int>(c.x.rows()));
  collision::SweptMesh om(Eigen::MatrixXi(o.faces), static_cast<int>(o.x.rows()));
  return static_cast<int>(collision::intersecting_face_pairs(cm, Eigen::MatrixXd(c.x), om, Eigen::MatrixXd(o.x)).size());
}
int self_pairs(const Cloth& c) {
  collision::SweptMesh cm(Eigen::MatrixXi(c.faces), static_cast<int>(c.x.rows()));
  return static_cast<int>(collision::self_intersecting_face_pairs(cm, Eigen::MatrixXd(c.x)).size());
}

// A triangle in the plane through p with unit normal n, circumradius r, counter-clockwise about n.
core::MatX3 triangle_around(const Vec3& p, const Vec3& n, double r) {
  Vec3 a = n.unitOrthogonal(), b = n.cross(a);
  core::MatX3 x(3, 3);
  for (int k = 0; k < 3; ++k) {
    const double t = 2 * M_PI * k / 3;
    x.row(k) = (p + r * (std::cos(t) * a + std::sin(t) * b)).transpose();
  }
  return x;
}

SeparationParams params_with(double delta) {
  SeparationParams p;
  p.projection_thickness = delta;
  return p;
}

}  // namespace

// A cloth triangle pierced by a box corner: afterwards no pair intersects and the corner lies
// at least δ (up to the tilt of the solve) on the box side of the cloth plane.
TEST(Separation, BoxCornerPiercingClothTriangleIsSeparated) {
  const double h = 0.1, delta = 0.005;
  SeparationObstacle o = box(Vec3::Zero(), Vec3::Constant(h));
  const Vec3 n = Vec3::Ones().normalized(), corner = Vec3::Constant(h);
  core::MatX3i f(1, 3);
  f << 0, 1, 2;
  Cloth c = cloth_of(triangle_around(corner - 0.02 * n, n, 0.3), f);
  ASSERT_GT(obstacle_pairs(c, o), 0);
  for (int i = 0; i < 3; ++i) ASSERT_GT((c.x.row(i).transpose() - o.x.row(7).transpose()).dot(n), -0.05);
  SeparationReport r = separate(c.view(), {o}, params_with(delta), ConstraintSolverParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.pairs, 0);
  EXPECT_EQ(obstacle_pairs(c, o), 0);
  const Vec3 a = c.x.row(0), b = c.x.row(1), d = c.x.row(2);
  const Vec3 cn = (b - a).cross(d - a).normalized();  // oriented like n (the triangle is CCW about n)
  ASSERT_GT(cn.dot(n), 0.9);
  EXPECT_GE((a - corner).dot(cn), 0.95 * delta);
}

// A cloth vertex inside the box below its top face moves out to δ above that face.
TEST(Separation, ClothVertexInsideObstacleLeavesByDelta) {
  const double delta = 0.002;
  SeparationObstacle o = box(Vec3(0, 0, -0.5), Vec3(0.5, 0.5, 0.5));  // top face z = 0
  core::MatX3 x(3, 3);
  x << -0.2, -0.2, 0.05, 0.2, -0.2, 0.05, 0.0, 0.2, -0.03;
  core::MatX3i f(1, 3);
  f << 0, 1, 2;
  Cloth c = cloth_of(x, f);
  SeparationReport r = separate(c.view(), {o}, params_with(delta), ConstraintSolverParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(obstacle_pairs(c, o), 0);
  EXPECT_GE(c.x(2, 2), delta - 1e-5);
  // Least motion: the vertices already outside stay (within solver tolerance).
  EXPECT_NEAR(c.x(0, 2), 0.05, 1e-4);
  EXPECT_NEAR(c.x(1, 2), 0.05, 1e-4);
}

// Two crossing cloth triangles end on the sides the pre-remesh lookup says, either way round.
TEST(Separation, CrossingSheetsGoToTheirPreRemeshSides) {
  const double delta = 0.003;
  core::MatX3 x(6, 3);
  x << -1, -1, 0, 1, -1, 0, 0, 1, 0,                      // A in z = 0
      -0.5, -0.2, 0.05, 0.5, -0.2, 0.05, 0.0, 0.3, -0.05;  // B crossing A
  core::MatX3i f(2, 3);
  f << 0, 1, 2, 3, 4, 5;
  for (double above : {1.0, -1.0}) {
    Cloth c = cloth_of(x, f);
    for (int i = 3; i < 6; ++i) c.u(i, 0) += 5.0;  // B's material region
    ASSERT_EQ(self_pairs(c), 1);
    // Before remeshing, B lay 0.1 above (or below) A.
    PreRemeshLookup lookup = [above](int face, const Eigen::Vector2d& u, Vec3& px, Vec3& pn) {
      const bool b = face == 1;
      EXPECT_EQ(b, u.x() > 2.5) << "the lookup's face and material point disagree";
      px = Vec3(b ? u.x() - 5 : u.x(), u.y(), b ? 0.1 * above : 0.0);
      pn = Vec3::UnitZ();
      return true;
    };
    SeparationReport r = separate(c.view(), {}, params_with(delta), ConstraintSolverParams{}, &lookup);
    EXPECT_TRUE(r.converged) << "above " << above;
    EXPECT_EQ(self_pairs(c), 0) << "above " << above;
    // Every B vertex lies on the lookup's side of A's plane (the δ margin holds along the
    // normal frozen at the start of the round; A may tilt a little in the solve).
    const Vec3 a0 = c.x.row(0), an = (Vec3(c.x.row(1)) - a0).cross(Vec3(c.x.row(2)) - a0).normalized();
    for (int i = 3; i < 6; ++i) EXPECT_GT(above * an.dot(Vec3(c.x.row(i)) - a0), 0.2 * delta) << "vertex " << i;
  }
}

// Without a lookup the current centroids decide the side; the pair is still separated.
TEST(Separation, WithoutLookupCentroidSideDecides) {
  core::MatX3 x(6, 3);
  x << -1, -1, 0, 1, -1, 0, 0, 1, 0, -0.5, -0.2, 0.05, 0.5, -0.2, 0.05, 0.0, 0.3, -0.05;
  core::MatX3i f(2, 3);
  f << 0, 1, 2, 3, 4, 5;
  Cloth c = cloth_of(x, f);
  SeparationReport r = separate(c.view(), {}, params_with(0.003), ConstraintSolverParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(self_pairs(c), 0);
  EXPECT_GT(r.pairs, 0);
}

// Pinned vertices keep their exact positions; the free vertex does the separating.
TEST(Separation, PinnedVerticesNeverMove) {
  const double h = 0.1, delta = 0.005;
  SeparationObstacle o = box(Vec3::Zero(), Vec3::Constant(h));
  const Vec3 n = Vec3::Ones().normalized(), corner = Vec3::Constant(h);
  core::MatX3i f(1, 3);
  f << 0, 1, 2;
  Cloth c = cloth_of(triangle_around(corner - 0.02 * n, n, 0.3), f);
  c.pinned[0] = c.pinned[1] = 1;
  const core::MatX3 start = c.x;
  SeparationReport r = separate(c.view(), {o}, params_with(delta), ConstraintSolverParams{});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(obstacle_pairs(c, o), 0);
  EXPECT_TRUE(c.x.row(0) == start.row(0));
  EXPECT_TRUE(c.x.row(1) == start.row(1));
  EXPECT_GT((c.x.row(2) - start.row(2)).norm(), 0.0);
}

// Random poses of a box corner piercing a cloth triangle (random rotation, depth, size, masses,
// one random pinned vertex): every pair is separated and the pin is untouched.
TEST(Separation, RandomCornerPiercingsAreSeparated) {
  const std::uint64_t seed = test::test_seed(20261213);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0), sym(-1.0, 1.0);
  const double h = 0.1, delta = 0.002;
  core::MatX3i f(1, 3);
  f << 0, 1, 2;
  int pierced = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(Eigen::Vector4d(sym(rng), sym(rng), sym(rng), sym(rng)).normalized())
                                  .toRotationMatrix();
    SeparationObstacle o = box(Vec3::Zero(), Vec3::Constant(h));
    for (int i = 0; i < 8; ++i) o.x.row(i) = (R * Vec3(o.x.row(i))).transpose();
    const Vec3 corner = o.x.row(7), n = (R * Vec3::Ones()).normalized();
    Vec3 tangent = n.unitOrthogonal();
    const Vec3 centre = corner - (0.005 + 0.025 * unit(rng)) * n + 0.05 * sym(rng) * tangent;
    Cloth c = cloth_of(triangle_around(centre, n, 0.3 + 0.1 * unit(rng)), f);
    for (int v = 0; v < 3; ++v) c.mass[v] = 0.5 + 1.5 * unit(rng);
    const int pin = static_cast<int>(rng() % 3);
    c.pinned[pin] = 1;
    if (obstacle_pairs(c, o) == 0) continue;
    ++pierced;
    const core::MatX3 start = c.x;
    SeparationReport r = separate(c.view(), {o}, params_with(delta), ConstraintSolverParams{});
    EXPECT_TRUE(r.converged) << "trial " << trial << " seed " << seed;
    EXPECT_EQ(obstacle_pairs(c, o), 0) << "trial " << trial << " seed " << seed;
    EXPECT_TRUE(c.x.row(pin) == start.row(pin)) << "pinned vertex " << pin << " seed " << seed;
  }
  EXPECT_GE(pierced, 15) << "seed " << seed;  // the poses really pierce
}

// The separation problem's gradients against central finite differences.
TEST(Separation, ProblemGradientsMatchFiniteDifferences) {
  SeparationObstacle o = box(Vec3::Zero(), Vec3::Constant(0.1));
  const Vec3 n = Vec3::Ones().normalized();
  core::MatX3i f(1, 3);
  f << 0, 1, 2;
  Cloth c = cloth_of(triangle_around(Vec3::Constant(0.1) - 0.02 * n, n, 0.3), f);
  c.mass << 1.0, 2.0, 0.5;
  core::MatX3 vn = core::MatX3::Zero(8, 3);
  for (int i = 0; i < 8; ++i) vn.row(i) = o.x.row(i).normalized();
  std::vector<SeparationConstraint> cons;
  for (int of = 0; of < 12; ++of) {
    auto cs = obstacle_pair_constraints(c.x, c.faces, 0, o, vn, of, 0.01);
    cons.insert(cons.end(), cs.begin(), cs.end());
  }
  ASSERT_FALSE(cons.empty());
  const core::MatX3 target = c.x;
  SeparationProblem p(cons, c.view(), target, 0.01);
  ASSERT_EQ(p.num_variables(), 9);
  Eigen::VectorXd z(9);
  for (int i = 0; i < 3; ++i) z.segment<3>(3 * i) = c.x.row(i).transpose() + Vec3(0.01 * i, -0.02, 0.03);
  Eigen::VectorXd grad, g;
  p.objective(z, grad);
  std::vector<SparseGradient> sg;
  p.constraints(z, g, &sg);
  ASSERT_GT(grad.norm(), 1e-6);
  const double eps = 1e-6;
  for (int d = 0; d < 9; ++d) {
    Eigen::VectorXd zp = z, zm = z, tmp, gp, gm;
    zp[d] += eps, zm[d] -= eps;
    EXPECT_NEAR((p.objective(zp, tmp) - p.objective(zm, tmp)) / (2 * eps), grad[d], 1e-6);
    p.constraints(zp, gp, nullptr), p.constraints(zm, gm, nullptr);
    for (int j = 0; j < p.num_constraints(); ++j) {
      double an = 0;
      for (std::size_t e = 0; e < sg[j].index.size(); ++e)
        if (sg[j].index[e] == d) an += sg[j].value[e];
      EXPECT_NEAR((gp[j] - gm[j]) / (2 * eps), an, 1e-6) << "constraint " << j << " variable " << d;
    }
  }
  double total = 0;
  for (const auto& s : sg)
    for (double v : s.value) total += std::abs(v);
  EXPECT_GT(total, 1e-3);
}

TEST(Separation, BadInputsAreRefused) {
  core::MatX3i f(1, 3);
  f << 0, 1, 2;
  Cloth c = cloth_of(triangle_around(Vec3::Zero(), Vec3::UnitZ(), 0.3), f);
  c.mass.resize(2);
  EXPECT_THROW(
      {
        try {
          separate(c.view(), {}, SeparationParams{}, ConstraintSolverParams{});
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("one row per vertex"), std::string::npos);
          throw;
        }
      },
      Error);
  Cloth d = cloth_of(triangle_around(Vec3::Zero(), Vec3::UnitZ(), 0.3), f);
  d.faces(0, 2) = 7;
  EXPECT_THROW(separate(d.view(), {}, SeparationParams{}, ConstraintSolverParams{}), Error);
  Cloth e = cloth_of(triangle_around(Vec3::Zero(), Vec3::UnitZ(), 0.3), f);
  SeparationObstacle o = box(Vec3::Zero(), Vec3::Constant(1));
  o.faces(3, 1) = 8;
  EXPECT_THROW(separate(e.view(), {o}, SeparationParams{}, ConstraintSolverParams{}), Error);
  SeparationCloth missing;
  EXPECT_THROW(separate(missing, {}, SeparationParams{}, ConstraintSolverParams{}), Error);
}

// Several cloths merged (cloth_of): the own cloth's face is separated from another cloth's face
// on the side the lookup gives while the other cloth, pinned by the caller, stays; pairs of two
// other cloths and, without self_collisions, pairs within the own cloth are not looked for.
TEST(Separation, BetweenClothsOnlyTheOwnClothsPairsAreSeparated) {
  const double delta = 0.003;
  core::MatX3 x(12, 3);
  x << -1, -1, 0, 1, -1, 0, 0, 1, 0,                        // face 0, cloth 0 (own), in z = 0
      -0.5, -0.2, 0.05, 0.5, -0.2, 0.05, 0.0, 0.3, -0.05,   // face 1, cloth 1, crossing face 0
      5 - 1, -1, 0, 5 + 1, -1, 0, 5, 1, 0,                  // face 2, cloth 1, at x = 5
      5 - 0.5, -0.2, 0.05, 5 + 0.5, -0.2, 0.05, 5, 0.3, -0.05;  // face 3, cloth 2, crossing face 2
  core::MatX3i f(4, 3);
  f << 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11;
  Cloth c = cloth_of(x, f);
  const std::vector<int> cloth_of_vertex = {0, 0, 0, 1, 1, 1, 1, 1, 1, 2, 2, 2};
  for (int i = 3; i < 12; ++i) c.pinned[i] = 1;  // the other cloths are held
  ASSERT_EQ(self_pairs(c), 2);
  // Before the remesh the own cloth lay 0.1 below the other one at every material point.
  PreRemeshLookup lookup = [&](int face, const Eigen::Vector2d& u, Vec3& px, Vec3& pn) {
    px = Vec3(u.x(), u.y(), cloth_of_vertex[f(face, 0)] == 0 ? -0.1 : 0.0);
    pn = Vec3::UnitZ();
    return true;
  };
  SeparationCloth view = c.view();
  view.cloth_of = &cloth_of_vertex;
  view.own = 0;
  SeparationParams p = params_with(delta);
  p.self_collisions = false;
  const core::MatX3 start = c.x;
  SeparationReport r = separate(view, {}, p, ConstraintSolverParams{}, &lookup);
  EXPECT_TRUE(r.converged) << "the pair of cloths 1 and 2 is not this separation's";
  EXPECT_EQ(r.remaining_self, 0);
  EXPECT_EQ(r.unsolvable, 0);
  EXPECT_TRUE(c.x.bottomRows(9) == start.bottomRows(9)) << "the other cloths do not move";
  // Every vertex of face 1 lies above the own face's plane (the δ margin holds along the normal
  // frozen at the start of the round; the face may tilt a little in the solve).
  const Vec3 a0 = c.x.row(0), an = (Vec3(c.x.row(1)) - a0).cross(Vec3(c.x.row(2)) - a0).normalized();
  for (int i = 3; i < 6; ++i) EXPECT_GT(an.dot(Vec3(c.x.row(i)) - a0), 0.2 * delta) << "vertex " << i;
  collision::SweptMesh cm(Eigen::MatrixXi(c.faces.topRows(2)), 12);
  EXPECT_TRUE(collision::self_intersecting_face_pairs(cm, Eigen::MatrixXd(c.x)).empty());
  // A cloth_of of the wrong length is refused.
  const std::vector<int> short_list = {0, 0};
  view.cloth_of = &short_list;
  try {
    separate(view, {}, p, ConstraintSolverParams{}, &lookup);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cloth_of"), std::string::npos) << e.what();
  }
}

// Within the own cloth, a crossing pair is separated only with self_collisions.
TEST(Separation, BetweenClothsTheOwnClothsSelfPairsFollowSelfCollisions) {
  core::MatX3 x(6, 3);
  x << -1, -1, 0, 1, -1, 0, 0, 1, 0, -0.5, -0.2, 0.05, 0.5, -0.2, 0.05, 0.0, 0.3, -0.05;
  core::MatX3i f(2, 3);
  f << 0, 1, 2, 3, 4, 5;
  const std::vector<int> one_cloth(6, 0);
  for (bool self : {false, true}) {
    Cloth c = cloth_of(x, f);
    SeparationCloth view = c.view();
    view.cloth_of = &one_cloth;
    SeparationParams p = params_with(0.003);
    p.self_collisions = self;
    SeparationReport r = separate(view, {}, p, ConstraintSolverParams{});
    EXPECT_EQ(r.pairs > 0, self) << "self_collisions " << self;
    EXPECT_EQ(self_pairs(c), self ? 0 : 1) << "self_collisions " << self;
  }
}
