// Exact predicates and triangle-triangle intersection: constructed crossing, touching and
// coplanar cases, invariance under relabelling, and penetration counts through the BVH equal a
// brute-force count over all face pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include <Eigen/Geometry>
#include <gmpxx.h>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/predicates.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;
using Tri = std::array<Vector3d, 3>;

namespace {

const Tri kUnit = {Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0)};

bool meet(const Tri& s, const Tri& t) {
  const bool r = col::triangles_intersect(s, t);
  EXPECT_EQ(r, col::triangles_intersect(t, s)) << "asymmetric";
  return r;
}

}  // namespace

TEST(CollisionPredicates, Orient3dIsExactNearDegeneracy) {
  const Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(col::orient3d(a, b, c, {0.3, 0.3, 1}), 1);
  EXPECT_EQ(col::orient3d(a, b, c, {0.3, 0.3, -1}), -1);
  EXPECT_EQ(col::orient3d(a, b, c, {0.3, 0.3, 0}), 0);
  EXPECT_EQ(col::orient3d(a, b, c, {0.3, 0.3, 1e-300}), 1);
  EXPECT_EQ(col::orient3d(a, b, c, {0.3, 0.3, -4.9e-324}), -1);
  // Points on a tilted plane through large coordinates: x + y + z = 2^30, exactly representable.
  const double big = std::ldexp(1.0, 30);
  const Vector3d p(big, 0, 0), q(0, big, 0), r(0, 0, big);
  EXPECT_EQ(col::orient3d(p, q, r, {big / 2, big / 4, big / 4}), 0);
  EXPECT_EQ(col::orient3d(p, q, r, {big / 2, big / 4, std::nextafter(big / 4, big)}), 1);
  EXPECT_EQ(col::orient3d(p, q, r, {big / 2, big / 4, std::nextafter(big / 4, 0.0)}), -1);
  // orient2d: the classic nearly-collinear points along y = x.
  const double e = std::ldexp(1.0, -52);
  EXPECT_EQ(col::orient2d({0.5, 0.5}, {12, 12}, {24, 24}), 0);
  EXPECT_EQ(col::orient2d({0.5 + e, 0.5}, {12, 12}, {24, 24}), -1);
  EXPECT_EQ(col::orient2d({0.5, 0.5 + e}, {12, 12}, {24, 24}), 1);
}

namespace {
// Rational reference determinants (GMP rationals, no filter).
int reference_orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const mpq_class ax(a.x()), ay(a.y()), bx(b.x()), by(b.y()), cx(c.x()), cy(c.y());
  return sgn((bx - ax) * (cy - ay) - (by - ay) * (cx - ax));
}
int reference_orient3d(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  const Vector3d* p[4] = {&a, &b, &c, &d};
  mpq_class e[3][3];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) e[i][k] = mpq_class((*p[i + 1])[k]) - mpq_class((*p[0])[k]);
  return sgn(e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) - e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
             e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]));
}
}  // namespace

// The predicates' shortcuts (a zero permanent means an exact zero) and their integer fallback
// agree with rational arithmetic on inputs built to reach them: points on axis-aligned lines and
// planes (shared coordinates), one-ulp perturbations off them, magnitudes from subnormal to
// 1e200, and exact zeros mixed in.
TEST(CollisionPredicates, AgreeWithRationalArithmeticOnDegenerateInputs) {
  const auto seed = loom::test::test_seed(31);
  std::cout << "seed " << seed << std::endl;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, 7);
  std::uniform_real_distribution<double> U(-1, 1);
  const double scales[] = {1.0, 1e-200, 1e200, 4.9e-324 * 1024, 0x1p-340, 0.6};
  auto coordinate = [&](double shared, double scale) {
    switch (pick(rng)) {
      case 0: case 1: case 2: return shared;                 // on the axis-aligned plane or line
      case 3: return std::nextafter(shared, HUGE_VAL);      // one ulp off it
      case 4: return 0.0;
      default: return scale * U(rng);
    }
  };
  int zeros3 = 0, zeros2 = 0;
  for (int round = 0; round < 20000; ++round) {
    const double scale = scales[round % 6];
    const double shared[3] = {scale * U(rng), scale * U(rng), round % 3 == 0 ? 0.6 : scale * U(rng)};
    Vector3d p[4];
    for (auto& x : p)
      for (int k = 0; k < 3; ++k) x[k] = coordinate(shared[k], scale);
    const int o3 = col::orient3d(p[0], p[1], p[2], p[3]);
    ASSERT_EQ(o3, reference_orient3d(p[0], p[1], p[2], p[3])) << "round " << round;
    zeros3 += o3 == 0;
    const Eigen::Vector2d a = p[0].head<2>(), b = p[1].head<2>(), c = p[2].head<2>();
    const int o2 = col::orient2d(a, b, c);
    ASSERT_EQ(o2, reference_orient2d(a, b, c)) << "round " << round;
    zeros2 += o2 == 0;
  }
  // The generator reaches the degenerate cases often, and not only them.
  EXPECT_GT(zeros3, 1000);
  EXPECT_LT(zeros3, 18000);
  EXPECT_GT(zeros2, 1000);
  EXPECT_LT(zeros2, 18000);
}

TEST(CollisionPredicates, NonFiniteInputsThrow) {
  const Vector3d o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), bad(0.2, std::nan(""), 1);
  try {
    col::orient3d(o, x, y, bad);
    FAIL() << "no error for NaN";
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("orient3d: non-finite coordinate"), std::string::npos) << e.what();
  }
  EXPECT_THROW(col::orient2d({0, 0}, {1, 0}, {HUGE_VAL, 1}), loom::Error);
  EXPECT_THROW(col::triangles_intersect(kUnit, {bad, x, y}), loom::Error);
}

TEST(CollisionTriangles, PiercingAndSeparated) {
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.2, 0.2, -1), Vector3d(0.3, 0.2, 1), Vector3d(0.2, 0.3, 1)}));
  EXPECT_FALSE(meet(kUnit, {Vector3d(0, 0, 1), Vector3d(1, 0, 1), Vector3d(0, 1, 1)}));
  // Crosses the plane outside the triangle.
  EXPECT_FALSE(meet(kUnit, {Vector3d(2, 2, -1), Vector3d(3, 2, 1), Vector3d(2, 3, 1)}));
  // Both edges cross through each other (neither contains a vertex of the other).
  EXPECT_TRUE(meet({Vector3d(0, -1, 0), Vector3d(2, -1, 0), Vector3d(1, 1, 0)},
                   {Vector3d(1, 0, -1), Vector3d(1, 0, 1), Vector3d(1, 3, 0)}));
}

TEST(CollisionTriangles, TouchingCountsAsIntersecting) {
  // A vertex exactly on the interior of the other face.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.25, 0.25, 0), Vector3d(0.3, 0.2, 1), Vector3d(0.2, 0.3, 1)}));
  // ... and just above it (by the smallest normal double).
  EXPECT_FALSE(meet(kUnit, {Vector3d(0.25, 0.25, 1e-300), Vector3d(0.3, 0.2, 1), Vector3d(0.2, 0.3, 1)}));
  // Vertex on vertex.
  EXPECT_TRUE(meet(kUnit, {Vector3d(1, 0, 0), Vector3d(2, 0, 1), Vector3d(2, 1, 1)}));
  // Edge crossing edge at one point, non-coplanar triangles.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.5, -0.5, 0), Vector3d(0.5, 0.5, 0), Vector3d(0.5, 0, 1)}));
  // A vertex exactly on the other's edge u + v = 1.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.5, 0.5, 0), Vector3d(1, 1, 1), Vector3d(1, 1, -1)}));
  EXPECT_FALSE(meet(kUnit, {Vector3d(0.5, std::nextafter(0.5, 1.0), 0), Vector3d(1, 1, 1), Vector3d(1, 1, 2)}));
}

TEST(CollisionTriangles, CoplanarCases) {
  // Overlapping.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.5, 0.1, 0), Vector3d(1.5, 0.1, 0), Vector3d(0.5, 1, 0)}));
  // One inside the other (no edges cross).
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.1, 0.1, 0), Vector3d(0.2, 0.1, 0), Vector3d(0.1, 0.2, 0)}));
  // Disjoint in the plane.
  EXPECT_FALSE(meet(kUnit, {Vector3d(1, 1, 0), Vector3d(2, 1, 0), Vector3d(1, 2, 0)}));
  // Sharing part of an edge (touching along a segment) and only a vertex.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.2, 0, 0), Vector3d(0.8, 0, 0), Vector3d(0.5, -1, 0)}));
  EXPECT_TRUE(meet(kUnit, {Vector3d(1, 0, 0), Vector3d(2, 0, 0), Vector3d(2, 1, 0)}));
  // In a tilted plane (no coordinate plane), with an exact-power-of-two layout.
  const Tri tilted = {Vector3d(0, 0, 0), Vector3d(1, 0, 1), Vector3d(0, 1, 1)};
  EXPECT_TRUE(meet(tilted, {Vector3d(0.25, 0.25, 0.5), Vector3d(2, 0, 2), Vector3d(0, 2, 2)}));
  EXPECT_FALSE(meet(tilted, {Vector3d(1, 1, 2), Vector3d(2, 1, 3), Vector3d(1, 2, 3)}));
}

TEST(CollisionTriangles, DegenerateTriangles) {
  // A zero-area triangle (a segment) piercing the unit triangle, and one beside it.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.2, 0.2, -1), Vector3d(0.2, 0.2, 1), Vector3d(0.2, 0.2, 0.5)}));
  EXPECT_FALSE(meet(kUnit, {Vector3d(2, 2, -1), Vector3d(2, 2, 1), Vector3d(2, 2, 0.5)}));
  // A point triangle on the face.
  EXPECT_TRUE(meet(kUnit, {Vector3d(0.2, 0.2, 0), Vector3d(0.2, 0.2, 0), Vector3d(0.2, 0.2, 0)}));
}

// Small-integer triangles (many coplanar and touching configurations): the answer does not depend
// on the order of the triangles or of their vertices, nor on an exact scaling and translation.
TEST(CollisionTriangles, InvariantUnderRelabellingAndExactScaling) {
  const auto seed = loom::test::test_seed(21);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> c(-2, 2);
  long hits = 0, total = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Tri s, t;
    for (auto& p : s) p = Vector3d(c(rng), c(rng), trial % 3 == 0 ? 0 : c(rng));
    for (auto& p : t) p = Vector3d(c(rng), c(rng), trial % 3 == 0 ? 0 : c(rng));
    const bool r = col::triangles_intersect(s, t);
    ASSERT_EQ(r, col::triangles_intersect(t, s)) << "trial " << trial << " seed " << seed;
    ASSERT_EQ(r, col::triangles_intersect({s[1], s[2], s[0]}, {t[2], t[1], t[0]})) << "trial " << trial;
    Tri s2 = s, t2 = t;
    const Vector3d shift(0.125, -3.5, 1024);
    for (auto& p : s2) p = 0.375 * p + shift;
    for (auto& p : t2) p = 0.375 * p + shift;
    ASSERT_EQ(r, col::triangles_intersect(s2, t2)) << "trial " << trial << " seed " << seed;
    hits += r, ++total;
  }
  EXPECT_GT(hits, total / 10);
  EXPECT_LT(hits, total - total / 10);
}

namespace {

// Independent reference: the separating-axis theorem in exact rationals. Two non-degenerate
// closed triangles are disjoint iff their projections on one of the axes n1, n2, e_i x f_j,
// n1 x e_i, n2 x f_j (the last two cover the coplanar case) are strictly separated.
using Q3 = std::array<mpq_class, 3>;
Q3 q3(const Vector3d& v) { return {mpq_class(v.x()), mpq_class(v.y()), mpq_class(v.z())}; }
Q3 sub(const Q3& a, const Q3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Q3 cross(const Q3& a, const Q3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
mpq_class dot(const Q3& a, const Q3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
bool is_zero(const Q3& a) { return a[0] == 0 && a[1] == 0 && a[2] == 0; }

bool sat_intersect(const Tri& s, const Tri& t) {
  const std::array<Q3, 3> P = {q3(s[0]), q3(s[1]), q3(s[2])}, R = {q3(t[0]), q3(t[1]), q3(t[2])};
  std::array<Q3, 3> e, f;
  for (int k = 0; k < 3; ++k) e[k] = sub(P[(k + 1) % 3], P[k]), f[k] = sub(R[(k + 1) % 3], R[k]);
  const Q3 n1 = cross(e[0], e[1]), n2 = cross(f[0], f[1]);
  std::vector<Q3> axes = {n1, n2};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) axes.push_back(cross(e[i], f[j]));
    axes.push_back(cross(n1, e[i]));
    axes.push_back(cross(n2, f[i]));
  }
  for (const Q3& a : axes) {
    if (is_zero(a)) continue;
    mpq_class lo1 = dot(a, P[0]), hi1 = lo1, lo2 = dot(a, R[0]), hi2 = lo2;
    for (int k = 1; k < 3; ++k) {
      const mpq_class x = dot(a, P[k]), y = dot(a, R[k]);
      if (x < lo1) lo1 = x;
      if (x > hi1) hi1 = x;
      if (y < lo2) lo2 = y;
      if (y > hi2) hi2 = y;
    }
    if (hi1 < lo2 || hi2 < lo1) return false;
  }
  return true;
}

}  // namespace

TEST(CollisionTriangles, AgreesWithExactSeparatingAxes) {
  const auto seed = loom::test::test_seed(23);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> c(-2, 2);
  std::uniform_real_distribution<double> r(-1, 1);
  long compared = 0, hits = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Tri s, t;
    const bool integer = trial % 4 != 0;  // integer grids: coplanar, touching, shared vertices
    const bool flat = trial % 3 == 0;
    for (auto* tri : {&s, &t})
      for (auto& p : *tri)
        p = integer ? Vector3d(c(rng), c(rng), flat ? 0 : c(rng)) : Vector3d(r(rng), r(rng), flat ? 0 : r(rng));
    if (((s[1] - s[0]).cross(s[2] - s[0])).squaredNorm() == 0 || ((t[1] - t[0]).cross(t[2] - t[0])).squaredNorm() == 0)
      continue;  // the reference needs proper triangles
    const bool expected = sat_intersect(s, t);
    ASSERT_EQ(col::triangles_intersect(s, t), expected) << "trial " << trial << " seed " << seed;
    ++compared, hits += expected;
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GT(hits, compared / 10);
  EXPECT_LT(hits, compared - compared / 10);
}

namespace {

Eigen::MatrixXi grid(int nx, int ny, int offset = 0) {
  Eigen::MatrixXi faces(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = offset + j * (nx + 1) + i, b = a + 1, c = a + nx + 1, e = c + 1;
      faces.row(f++) << a, b, e;
      faces.row(f++) << a, e, c;
    }
  return faces;
}

Tri tri(const Eigen::MatrixXi& F, const Eigen::MatrixXd& x, int f) {
  return {x.row(F(f, 0)).transpose(), x.row(F(f, 1)).transpose(), x.row(F(f, 2)).transpose()};
}

}  // namespace

TEST(CollisionTriangles, PenetrationCountsEqualBruteForce) {
  const auto seed = loom::test::test_seed(22);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  const int nx = 10, ny = 10;
  Eigen::MatrixXd cloth((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) cloth.row(j * (nx + 1) + i) << i / 10.0, j / 10.0, 0.05 * d(rng);
  // The obstacle: a coarse plate at z = 0 (some cloth faces pass through it) and the cloth's
  // grid lines; the cloth folded onto itself for self-intersections.
  Eigen::MatrixXd plate(9, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) plate.row(j * 3 + i) << i * 0.5, j * 0.5, 0.0;
  col::SweptMesh a(grid(nx, ny), int(cloth.rows())), b(grid(2, 2), 9);
  const auto found = col::intersecting_face_pairs(a, cloth, b, plate);
  std::vector<std::array<int, 2>> brute;
  for (int f = 0; f < a.faces().rows(); ++f)
    for (int g = 0; g < b.faces().rows(); ++g)
      if (col::triangles_intersect(tri(a.faces(), cloth, f), tri(b.faces(), plate, g))) brute.push_back({f, g});
  EXPECT_EQ(found, brute);
  EXPECT_GT(brute.size(), 20u);

  // Self: fold the sheet along x = 0.5 with noise so that the layers interpenetrate.
  Eigen::MatrixXd folded = cloth;
  for (int v = 0; v < folded.rows(); ++v) {
    const double x = folded(v, 0);
    if (x > 0.5) folded(v, 0) = 1 - x + 0.01 * d(rng), folded(v, 2) = 0.01 * d(rng);
  }
  const auto self = col::self_intersecting_face_pairs(a, folded);
  std::vector<std::array<int, 2>> self_brute;
  const auto& F = a.faces();
  for (int f = 0; f < F.rows(); ++f)
    for (int g = f + 1; g < F.rows(); ++g) {
      bool adjacent = false;
      for (int k = 0; k < 3; ++k) adjacent |= F(g, 0) == F(f, k) || F(g, 1) == F(f, k) || F(g, 2) == F(f, k);
      if (!adjacent && col::triangles_intersect(tri(F, folded, f), tri(F, folded, g))) self_brute.push_back({f, g});
    }
  EXPECT_EQ(self, self_brute);
  EXPECT_GT(self_brute.size(), 10u);
  // The flat sheet has no self-intersections.
  Eigen::MatrixXd flat = cloth;
  flat.col(2).setZero();
  EXPECT_TRUE(col::self_intersecting_face_pairs(a, flat).empty());
}
