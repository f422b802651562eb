// Continuous collision detection: constructed vertex-face and edge-edge cases with known first
// contact times (including coplanar, parallel and touching-at-the-ends cases), random cases with
// a planted root, and agreement of the filtered and the exact-only evaluation.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/ccd.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;

namespace {

// Static triangle in z = 0 with corners (0,0,0), (1,0,0), (0,1,0).
col::CcdResult vf_static_face(const Vector3d& p0, const Vector3d& p1, const col::CcdParams& params = {}) {
  const Vector3d f0(0, 0, 0), f1(1, 0, 0), f2(0, 1, 0);
  return col::vertex_face_ccd(p0, f0, f1, f2, p1, f0, f1, f2, params);
}

// Static edge a from (0,0,0) to (1,0,0) against a moving edge b.
col::CcdResult ee_static_a(const Vector3d& b00, const Vector3d& b10, const Vector3d& b01, const Vector3d& b11) {
  const Vector3d a0(0, 0, 0), a1(1, 0, 0);
  return col::edge_edge_ccd(a0, a1, b00, b10, a0, a1, b01, b11);
}

constexpr double kToiSlack = 1e-5;  // how far below the true contact time the bound may be
// When the contact set is a curve (parallel edges, a degenerate face), the refinement budget
// (CcdParams::toi_boxes) runs out before the bound is that tight; it stays a lower bound.
constexpr double kDegenerateToiSlack = 1e-4;

}  // namespace

TEST(CollisionCcd, VertexThroughFaceInterior) {
  const auto r = vf_static_face({0.25, 0.25, 1}, {0.25, 0.25, -1});
  ASSERT_TRUE(r.hit);
  EXPECT_LE(r.toi, 0.5);
  EXPECT_GT(r.toi, 0.5 - kToiSlack);
  EXPECT_NEAR(r.u, 0.25, 1e-5);
  EXPECT_NEAR(r.v, 0.25, 1e-5);
  EXPECT_FALSE(r.capped);
}

TEST(CollisionCcd, VertexMissesFaceOutside) {
  EXPECT_FALSE(vf_static_face({2, 0.25, 1}, {2, 0.25, -1}).hit);
  // Passes just outside the hypotenuse u + v = 1.
  EXPECT_FALSE(vf_static_face({0.51, 0.51, 1}, {0.51, 0.51, -1}).hit);
}

TEST(CollisionCcd, VertexTouchesFaceAtEndOfStep) {
  const auto r = vf_static_face({0.25, 0.25, 1}, {0.25, 0.25, 0});
  ASSERT_TRUE(r.hit);
  EXPECT_LE(r.toi, 1.0);
  EXPECT_GT(r.toi, 1.0 - kToiSlack);
}

TEST(CollisionCcd, VertexOnFaceAtStartOfStep) {
  const auto r = vf_static_face({0.25, 0.25, 0}, {0.25, 0.25, 1});
  ASSERT_TRUE(r.hit);
  EXPECT_EQ(r.toi, 0.0);
}

TEST(CollisionCcd, VertexTouchesFaceCornerExactly) {
  // The vertex arrives exactly on corner f1 = (1,0,0) at t = 1: a single-point contact.
  const auto r = vf_static_face({1, 0, 1}, {1, 0, 0});
  ASSERT_TRUE(r.hit);
  EXPECT_GT(r.toi, 1.0 - kToiSlack);
  // Just beyond the corner along x it never touches.
  EXPECT_FALSE(vf_static_face({1.001, 0, 1}, {1.001, 0, 0}).hit);
}

TEST(CollisionCcd, CoplanarVertexEntersFace) {
  // Moving inside the plane z = 0, crossing the edge x = 0 at t = 0.5.
  const auto r = vf_static_face({-1, 0.25, 0}, {1, 0.25, 0});
  ASSERT_TRUE(r.hit);
  EXPECT_LE(r.toi, 0.5);
  EXPECT_GT(r.toi, 0.5 - kToiSlack);
  // In the plane but always outside.
  EXPECT_FALSE(vf_static_face({-1, -1, 0}, {-0.5, -1, 0}).hit);
}

TEST(CollisionCcd, DegenerateFaceStillDetected) {
  // A face collapsed to a segment from (0,0,0) to (1,0,0); the vertex crosses it at t = 0.25.
  const Vector3d f0(0, 0, 0), f1(1, 0, 0), f2(0.5, 0, 0);
  const auto r = col::vertex_face_ccd({0.5, 1, 0}, f0, f1, f2, {0.5, -3, 0}, f0, f1, f2);
  ASSERT_TRUE(r.hit);
  EXPECT_LE(r.toi, 0.25);
  EXPECT_GT(r.toi, 0.25 - kDegenerateToiSlack);
}

TEST(CollisionCcd, SlidingParallelIsDecidedExactly) {
  // A vertex sliding parallel to the face: any positive height, however small, is a certified
  // miss (the height's sign is exact); at height 0 it touches from the start.
  EXPECT_FALSE(vf_static_face({0.1, 0.1, 1e-3}, {0.3, 0.3, 1e-3}).hit);
  EXPECT_FALSE(vf_static_face({0.1, 0.1, 1e-300}, {0.3, 0.3, 1e-300}).hit);
  EXPECT_FALSE(vf_static_face({0.1, 0.1, -1e-300}, {0.3, 0.3, -1e-300}).hit);
  const auto r = vf_static_face({0.1, 0.1, 0}, {0.3, 0.3, 0});
  EXPECT_TRUE(r.hit);
  EXPECT_EQ(r.toi, 0.0);
}

TEST(CollisionCcd, CrossingEdges) {
  // Edge b along y, falling through edge a (along x) at t = 0.5, meeting at a's midpoint.
  const auto r = ee_static_a({0.5, -1, 1}, {0.5, 1, 1}, {0.5, -1, -1}, {0.5, 1, -1});
  ASSERT_TRUE(r.hit);
  EXPECT_LE(r.toi, 0.5);
  EXPECT_GT(r.toi, 0.5 - kToiSlack);
  EXPECT_NEAR(r.u, 0.5, 1e-5);
  EXPECT_NEAR(r.v, 0.5, 1e-5);
}

TEST(CollisionCcd, EdgesPassingBesideEachOther) {
  // Edge b falls past the end of edge a (x = 1.5 > 1).
  EXPECT_FALSE(ee_static_a({1.5, -1, 1}, {1.5, 1, 1}, {1.5, -1, -1}, {1.5, 1, -1}).hit);
}

TEST(CollisionCcd, ParallelCoplanarEdgesOverlapping) {
  // Parallel edges in z = 0 approaching along y; they meet over x in [0.5, 1] at t = 0.5.
  const auto r = ee_static_a({0.5, 1, 0}, {1.5, 1, 0}, {0.5, -1, 0}, {1.5, -1, 0});
  ASSERT_TRUE(r.hit);
  EXPECT_LE(r.toi, 0.5);
  EXPECT_GT(r.toi, 0.5 - kDegenerateToiSlack);
  // Same motion shifted so the x ranges do not overlap.
  EXPECT_FALSE(ee_static_a({1.5, 1, 0}, {2.5, 1, 0}, {1.5, -1, 0}, {2.5, -1, 0}).hit);
}

TEST(CollisionCcd, CollinearEdgesTouchingAtStart) {
  // Static collinear edges sharing the point (1,0,0).
  const auto r = ee_static_a({1, 0, 0}, {2, 0, 0}, {1, 0, 0}, {2, 0, 0});
  ASSERT_TRUE(r.hit);
  EXPECT_EQ(r.toi, 0.0);
  // Collinear with a gap.
  EXPECT_FALSE(ee_static_a({1.001, 0, 0}, {2, 0, 0}, {1.001, 0, 0}, {2, 0, 0}).hit);
}

TEST(CollisionCcd, EdgesTouchAtEndOfStep) {
  const auto r = ee_static_a({0.5, -1, 1}, {0.5, 1, 1}, {0.5, -1, 0}, {0.5, 1, 0});
  ASSERT_TRUE(r.hit);
  EXPECT_GT(r.toi, 1.0 - kToiSlack);
}

// Random pairs with a planted contact at (t*, u*, v*): the test must report it, no later than t*.
TEST(CollisionCcd, PlantedRootsAreAlwaysFound) {
  const auto seed = loom::test::test_seed(20261213);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1, 1), param(0.15, 0.85);
  auto rv = [&] { return Vector3d(coord(rng), coord(rng), coord(rng)); };
  for (int trial = 0; trial < 300; ++trial) {
    const double t = param(rng);
    {  // vertex-face
      const double u = 0.5 * param(rng), v = 0.5 * param(rng);
      Vector3d f0[2] = {rv(), rv()}, f1[2] = {rv(), rv()}, f2[2] = {rv(), rv()};
      auto at = [t](const Vector3d* x) { return ((1 - t) * x[0] + t * x[1]).eval(); };
      const Vector3d contact = (1 - u - v) * at(f0) + u * at(f1) + v * at(f2);
      const Vector3d p0 = rv(), p1 = (contact - (1 - t) * p0) / t;
      const auto r = col::vertex_face_ccd(p0, f0[0], f1[0], f2[0], p1, f0[1], f1[1], f2[1]);
      ASSERT_TRUE(r.hit) << "VF trial " << trial << " seed " << seed;
      EXPECT_LE(r.toi, t + 1e-9) << "VF trial " << trial << " seed " << seed;
    }
    {  // edge-edge
      const double u = param(rng), v = param(rng);
      Vector3d a0[2] = {rv(), rv()}, a1[2] = {rv(), rv()}, b0[2] = {rv(), rv()};
      auto at = [t](const Vector3d* x) { return ((1 - t) * x[0] + t * x[1]).eval(); };
      const Vector3d contact = (1 - u) * at(a0) + u * at(a1);
      const Vector3d b1t = (contact - (1 - v) * at(b0)) / v;
      const Vector3d b10 = rv(), b11 = (b1t - (1 - t) * b10) / t;
      const auto r = col::edge_edge_ccd(a0[0], a1[0], b0[0], b10, a0[1], a1[1], b0[1], b11);
      ASSERT_TRUE(r.hit) << "EE trial " << trial << " seed " << seed;
      EXPECT_LE(r.toi, t + 1e-9) << "EE trial " << trial << " seed " << seed;
    }
  }
}

// Every sign the filter decides is the exact sign, so the filtered and the exact-only runs take
// the same decisions everywhere; includes exactly coplanar integer configurations and pieces of
// a flat grid-aligned sheet falling rigidly (every z equal: F_z and the normal direction vanish
// identically, and many corner values are exact zeros, which the doubles' exact path decides).
TEST(CollisionCcd, FilterAgreesWithExactArithmetic) {
  const auto seed = loom::test::test_seed(7);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> small(-3, 3);
  std::uniform_real_distribution<double> coord(-1, 1);
  col::CcdParams exact;
  exact.exact_only = true;
  exact.max_boxes = 20000;
  col::CcdParams filtered = exact;
  filtered.exact_only = false;
  long filtered_exact_signs = 0, exact_only_signs = 0, hits = 0;
  std::uniform_int_distribution<int> cell(0, 6);
  std::uniform_int_distribution<int> scale_pick(0, 3);
  for (int trial = 0; trial < 320; ++trial) {
    // 0: small integers (many exact zeros, coplanarities); 1: flat grid pieces (below);
    // 2: random; 3: mixed scales, components near 1, near 2^-100 and signed zeros, so that the
    // coefficients' inputs span more than 120 bits (the GMP path of the coefficients)
    const int kind_of_trial = trial % 4;
    const bool integer = kind_of_trial == 0, grid = kind_of_trial == 1, mixed = kind_of_trial == 3;
    auto component = [&] {
      const double c = coord(rng);
      switch (scale_pick(rng)) {
        case 0: return std::ldexp(c, -100);
        case 1: return trial % 8 == 3 ? -0.0 : 0.0;
        default: return c;
      }
    };
    auto rv = [&] {
      if (integer) return Vector3d(small(rng), small(rng), 0.5 * small(rng) * (trial % 8 == 0 ? 0 : 1));
      if (mixed) return Vector3d(component(), component(), component());
      return Vector3d(coord(rng), coord(rng), coord(rng));
    };
    Vector3d x[8];
    for (auto& p : x) p = rv();
    if (grid) {  // start points on a 1/64 grid at z = 0.6, all moving by the same small drop
      const Vector3d drop(cell(rng) == 0 ? 1.0 / 512 : 0.0, 0, -1.0 / 256);
      for (int k = 0; k < 4; ++k) {  // x[0..3] at the start, x[4..7] at the end
        x[k] = Vector3d(cell(rng) / 64.0, cell(rng) / 64.0, 0.6);
        x[k + 4] = x[k] + drop;
      }
    }
    for (int kind = 0; kind < 2; ++kind) {
      const auto run = [&](const col::CcdParams& p) {
        return kind ? col::edge_edge_ccd(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], p)
                    : col::vertex_face_ccd(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], p);
      };
      const auto a = run(filtered), b = run(exact);
      ASSERT_EQ(a.hit, b.hit) << "trial " << trial << " kind " << kind << " seed " << seed;
      EXPECT_EQ(a.toi, b.toi) << "trial " << trial << " kind " << kind << " seed " << seed;
      EXPECT_EQ(a.boxes, b.boxes) << "trial " << trial << " kind " << kind << " seed " << seed;
      filtered_exact_signs += a.exact_signs;
      exact_only_signs += b.exact_signs;
      hits += a.hit;
    }
  }
  EXPECT_GT(hits, 10);  // the comparison covered contacts, not only misses
  EXPECT_LT(filtered_exact_signs, exact_only_signs);
  std::cout << "hits " << hits << ", signs left to GMP by the filter " << filtered_exact_signs << "\n";
}

// Coordinates near the ends of the double range: the filter steps aside (its products would
// underflow or overflow) and the exact path decides alone.
TEST(CollisionCcd, ExtremeMagnitudesAreExact) {
  for (int exponent : {-1000, -520, 500, 1000}) {
    const double s = std::ldexp(1.0, exponent);
    col::CcdParams params;
    params.tolerance = 1e-6 * s;  // the tolerance is absolute: scale it with the geometry
    const Vector3d f0(0, 0, 0), f1(s, 0, 0), f2(0, s, 0);
    const auto hit = col::vertex_face_ccd(Vector3d(0.25 * s, 0.25 * s, s), f0, f1, f2,
                                          Vector3d(0.25 * s, 0.25 * s, -s), f0, f1, f2, params);
    ASSERT_TRUE(hit.hit) << "scale 2^" << exponent;
    EXPECT_LE(hit.toi, 0.5);
    EXPECT_GT(hit.toi, 0.5 - kToiSlack);
    // Sliding a tiny (relative 2^-40) height above the face: a certified miss.
    const double h = std::ldexp(s, -40);
    EXPECT_FALSE(col::vertex_face_ccd(Vector3d(0.1 * s, 0.1 * s, h), f0, f1, f2, Vector3d(0.3 * s, 0.3 * s, h), f0,
                                      f1, f2, params).hit)
        << "scale 2^" << exponent;
  }
}

TEST(CollisionCcd, FlatArrayForms) {
  Eigen::MatrixXd x0(4, 3), x1(4, 3);
  x0 << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.25, 0.25, 1;
  x1 = x0;
  x1(3, 2) = -1;
  const auto r = col::vertex_face_ccd(x0, x1, 3, {0, 1, 2});
  ASSERT_TRUE(r.hit);
  EXPECT_GT(r.toi, 0.5 - kToiSlack);
  EXPECT_TRUE(col::edge_edge_ccd(x0, x1, {0, 1}, {2, 3}).hit == false);
}

TEST(CollisionCcd, BadInputsThrowClearErrors) {
  const Vector3d o(0, 0, 0), nan(std::nan(""), 0, 0);
  EXPECT_THROW(vf_static_face(nan, o), loom::Error);
  try {
    vf_static_face(o, nan);
    FAIL() << "no error for a NaN coordinate";
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  col::CcdParams bad;
  bad.tolerance = 0;
  EXPECT_THROW(vf_static_face(o, o, bad), loom::ConfigError);
  bad = {};
  bad.max_depth = 51;
  EXPECT_THROW(vf_static_face(o, o, bad), loom::ConfigError);
  bad = {};
  bad.toi_time_bias = 0;
  EXPECT_THROW(vf_static_face(o, o, bad), loom::ConfigError);
  bad = {};
  bad.max_boxes = 0;
  EXPECT_THROW(vf_static_face(o, o, bad), loom::ConfigError);
  Eigen::MatrixXd x0 = Eigen::MatrixXd::Zero(3, 3);
  try {
    col::vertex_face_ccd(x0, x0, 5, {0, 1, 2});
    FAIL() << "no error for an out-of-range vertex";
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 5 out of range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(col::vertex_face_ccd(x0, Eigen::MatrixXd::Zero(4, 3), 0, {0, 1, 2}), loom::Error);
}

TEST(CollisionCcd, ParamsReadStrictlyFromJson) {
  col::CcdParams p;
  loom::core::read_params(loom::core::json::parse(R"({"tolerance": 1e-8, "toi_boxes": 5})"), p, "collision.ccd");
  EXPECT_EQ(p.tolerance, 1e-8);
  EXPECT_EQ(p.toi_boxes, 5);
  EXPECT_EQ(loom::core::params_to_json(p)["max_depth"], 50);
  try {
    loom::core::read_params(loom::core::json::parse(R"({"tolerence": 1e-8})"), p, "collision.ccd");
    FAIL() << "misspelt key accepted";
  } catch (const loom::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("collision.ccd"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loom::core::read_params(loom::core::json::parse(R"({"max_depth": 60})"), p, "collision.ccd"),
               loom::ConfigError);
}
