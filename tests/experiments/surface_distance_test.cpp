// Surface distances (analysis/surface_distance): exact point-triangle distance in every Voronoi
// region, the Hausdorff branch and bound against brute force on seeded random meshes, a rigid
// offset, a maximum inside a triangle, degenerate input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>
#include <regex>

#include "loom/core/errors.hpp"
#include "loom/experiments/analysis/surface_distance.hpp"
#include "test_support.hpp"

using loom::experiments::analysis::DistanceParams;
using loom::experiments::analysis::TriangleSurface;
using loom::experiments::analysis::TriangleTree;
namespace an = loom::experiments::analysis;
using V3 = Eigen::Vector3d;

namespace {

// A height field over [0, 1]^2: (nx + 1) x (ny + 1) vertices, two triangles per square.
TriangleSurface grid(int nx, int ny, const std::function<double(double, double)>& z, const std::string& name) {
  TriangleSurface s;
  s.name = name;
  s.x.resize((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = double(i) / nx, y = double(j) / ny;
      s.x.row(j * (nx + 1) + i) << x, y, z(x, y);
    }
  s.faces.resize(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int v = j * (nx + 1) + i;
      if ((i + j) % 2) {
        s.faces.row(f++) << v, v + 1, v + nx + 2;
        s.faces.row(f++) << v, v + nx + 2, v + nx + 1;
      } else {
        s.faces.row(f++) << v, v + 1, v + nx + 1;
        s.faces.row(f++) << v + 1, v + nx + 2, v + nx + 1;
      }
    }
  return s;
}

V3 corner(const TriangleSurface& s, int f, int k) { return s.x.row(s.faces(f, k)).transpose(); }

// Brute force: the distance from p to every triangle of s.
double brute_distance(const V3& p, const TriangleSurface& s) {
  double best = std::numeric_limits<double>::infinity();
  for (int f = 0; f < s.faces.rows(); ++f)
    best = std::min(best, an::point_triangle_distance(p, corner(s, f, 0), corner(s, f, 1), corner(s, f, 2)));
  return best;
}

// Dense samples of every triangle of s: a barycentric grid with n segments per edge.
std::vector<V3> samples(const TriangleSurface& s, int n) {
  std::vector<V3> out;
  for (int f = 0; f < s.faces.rows(); ++f)
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        out.push_back(corner(s, f, 0) + (double(i) / n) * (corner(s, f, 1) - corner(s, f, 0)) +
                      (double(j) / n) * (corner(s, f, 2) - corner(s, f, 0)));
  return out;
}

}  // namespace

TEST(SurfaceDistance, PointTriangleEveryRegion) {
  const V3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    V3 p;
    double d;
    const char* region;
  };
  const Case cases[] = {
      {{0.2, 0.2, 3}, 3, "inside"},
      {{0.2, 0.2, -0.5}, 0.5, "inside, below"},
      {{-1, -1, 0}, std::sqrt(2.0), "corner a"},
      {{3, -1, 1}, std::sqrt(4.0 + 1 + 1), "corner b"},
      {{-0.5, 2, 0}, std::sqrt(0.25 + 1), "corner c"},
      {{0.5, -2, 1}, std::sqrt(5.0), "edge ab"},
      {{2, 2, 0}, 3 / std::sqrt(2.0), "edge bc"},
      {{-2, 0.5, 0}, 2, "edge ca"},
  };
  for (const auto& k : cases) {
    EXPECT_NEAR(an::point_triangle_distance(k.p, a, b, c), k.d, 1e-14) << k.region;
    EXPECT_NEAR((an::closest_point_on_triangle(k.p, a, b, c) - k.p).norm(), k.d, 1e-14) << k.region;
  }
  // Zero area: the distance to the segment.
  EXPECT_NEAR(an::point_triangle_distance(V3(0.5, 1, 0), a, b, V3(2, 0, 0)), 1.0, 1e-14);
}

TEST(SurfaceDistance, PointTriangleAgainstDenseSampling) {
  const auto seed = loom::test::test_seed(7);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const int n = 200;  // barycentric grid on the triangle
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d t = loom::test::random_matrix<Eigen::Matrix3d>(rng);
    const V3 p = loom::test::random_matrix<V3>(rng, 3, 1, -2, 2);
    const V3 a = t.col(0), b = t.col(1), c = t.col(2);
    const double exact = an::point_triangle_distance(p, a, b, c);
    const V3 q = an::closest_point_on_triangle(p, a, b, c);
    double sampled = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        sampled = std::min(sampled, (a + (double(i) / n) * (b - a) + (double(j) / n) * (c - a) - p).norm());
    const double spacing = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()}) / n;
    EXPECT_LE(exact, sampled + 1e-12) << "trial " << trial << " seed " << seed;
    EXPECT_GE(exact, sampled - spacing) << "trial " << trial << " seed " << seed;
    EXPECT_NEAR((q - p).norm(), exact, 1e-12);
    // q lies in the triangle: barycentric coordinates in [0, 1].
    const V3 n3 = (b - a).cross(c - a);
    EXPECT_NEAR(n3.dot(q - a), 0.0, 1e-12);
  }
}

TEST(SurfaceDistance, HausdorffAgreesWithBruteForceOnRandomMeshes) {
  const auto seed = loom::test::test_seed(11);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> h(-0.15, 0.15);
  double worst_over = 0, worst_under = 0;  // brute force above the value, below the upper bound
  for (int trial = 0; trial < 6; ++trial) {
    // Two bumpy sheets of different resolution (so maxima fall inside triangles, on ridges).
    const auto ca = loom::test::random_matrix<Eigen::VectorXd>(rng, 4, 1, -0.2, 0.2);
    const auto cb = loom::test::random_matrix<Eigen::VectorXd>(rng, 4, 1, -0.2, 0.2);
    TriangleSurface a = grid(3 + trial % 3, 4, [&](double x, double y) { return ca[0] * std::sin(5 * x + ca[1]) + ca[2] * y * y; }, "A");
    TriangleSurface b = grid(7, 6, [&](double x, double y) { return cb[0] * std::cos(4 * y + cb[1]) + cb[3] * x; }, "B");
    for (int v = 0; v < b.x.rows(); ++v) b.x(v, 2) += h(rng) * 0.3;
    DistanceParams params;
    const TriangleTree tb(b);
    const an::DirectedHausdorff r = an::directed_hausdorff(a, tb, params);
    double brute = 0;
    for (const V3& p : samples(a, 24)) brute = std::max(brute, brute_distance(p, b));
    const double vertex_only = an::vertex_hausdorff(a, tb);
    SCOPED_TRACE("trial " + std::to_string(trial) + " seed " + std::to_string(seed));
    worst_over = std::max(worst_over, brute - r.value), worst_under = std::max(worst_under, r.upper_bound - brute);
    EXPECT_FALSE(r.capped);
    EXPECT_LE(r.value, r.upper_bound);
    EXPECT_LE(r.upper_bound - r.value, r.tolerance + 1e-15);
    // The brute-force maximum is a value of d(., B) on A, so at most the true maximum <= upper.
    EXPECT_LE(brute, r.upper_bound + 1e-12);
    EXPECT_GE(r.value, brute - r.tolerance - 1e-12);
    EXPECT_LE(vertex_only, r.value + 1e-15);
    // The reported point is on the reported face and attains the value.
    EXPECT_NEAR(brute_distance(r.point, b), r.value, 1e-12);
    EXPECT_NEAR(an::point_triangle_distance(r.point, corner(a, r.face, 0), corner(a, r.face, 1), corner(a, r.face, 2)),
                0.0, 1e-12);
    // The mean: the tree's distances at the quadrature points equal brute force, and the
    // quadrature is close to a much finer one.
    DistanceParams fine = params;
    fine.mean_level = 5;
    const double mean = an::directed_mean_distance(a, tb, params), mean_fine = an::directed_mean_distance(a, tb, fine);
    EXPECT_NEAR(mean, mean_fine, 0.05 * mean_fine + 1e-4);
    // Determinism: the same answer twice.
    const an::DirectedHausdorff again = an::directed_hausdorff(a, tb, params);
    EXPECT_EQ(again.value, r.value);
    EXPECT_EQ(again.face, r.face);
    EXPECT_EQ(again.upper_bound, r.upper_bound);
  }
  std::printf("brute force - value <= %g m, upper bound - brute force <= %g m\n", worst_over, worst_under);
}

TEST(SurfaceDistance, MeanQuadratureEqualsBruteForceAtItsPoints) {
  const auto seed = loom::test::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  TriangleSurface a = grid(4, 3, [&](double x, double y) { return 0.2 * x * y; }, "A");
  TriangleSurface b = grid(5, 5, [&](double, double) { return 0.0; }, "B");
  for (int v = 0; v < b.x.rows(); ++v) b.x(v, 2) = u(rng);
  DistanceParams params;
  params.mean_level = 1;  // 4 centroids per triangle: (1/6, 1/6), (2/3, 1/6), (1/6, 2/3), (1/3, 1/3)
  double weighted = 0, area = 0;
  const double bary[4][2] = {{1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6}, {1.0 / 6, 2.0 / 3}, {1.0 / 3, 1.0 / 3}};
  for (int f = 0; f < a.faces.rows(); ++f) {
    const V3 p0 = corner(a, f, 0), e1 = corner(a, f, 1) - p0, e2 = corner(a, f, 2) - p0;
    const double w = 0.5 * e1.cross(e2).norm() / 4;
    for (const auto& s : bary) weighted += w * brute_distance(p0 + s[0] * e1 + s[1] * e2, b), area += w;
  }
  EXPECT_NEAR(an::directed_mean_distance(a, TriangleTree(b), params), weighted / area, 1e-14) << "seed " << seed;
}

TEST(SurfaceDistance, RigidOffsetAlongTheNormalIsTheOffset) {
  // A tilted flat sheet and the same sheet moved by d along its unit normal.
  TriangleSurface a = grid(6, 5, [](double x, double y) { return 0.3 * x - 0.2 * y; }, "A");
  const V3 n = V3(-0.3, 0.2, 1.0).normalized();
  for (double d : {0.02, 0.5}) {
    TriangleSurface b = a;
    b.name = "B";
    for (int v = 0; v < b.x.rows(); ++v) b.x.row(v) += d * n.transpose();
    const an::SurfaceDistance r = an::surface_distance(a, b);
    EXPECT_NEAR(r.hausdorff, d, 1e-12);
    EXPECT_NEAR(r.a_to_b.value, d, 1e-12);
    EXPECT_NEAR(r.b_to_a.value, d, 1e-12);
    EXPECT_NEAR(r.mean, d, 1e-12);
    EXPECT_NEAR(r.mean_a_to_b, d, 1e-12);
    EXPECT_GE(r.hausdorff_upper, d - 1e-12);
    EXPECT_LE(r.hausdorff_upper, d + r.a_to_b.tolerance + 1e-12);
  }
  // Identical surfaces: zero.
  const an::SurfaceDistance z = an::surface_distance(a, a);
  EXPECT_NEAR(z.hausdorff, 0.0, 1e-15);
  EXPECT_NEAR(z.mean, 0.0, 1e-15);
}

TEST(SurfaceDistance, MaximumInsideATriangleIsFound) {
  // A: one equilateral triangle at z = 0. B: three triangles at z = -h, each with one edge under
  // an edge of A and its third corner outside. d(p, B) = sqrt(dist(p, nearest edge)^2 + h^2), so
  // the maximum is at A's incentre, sqrt(r^2 + h^2) with r = 1 / (2 sqrt 3); at A's corners it is h.
  const double h = 0.1, s3 = std::sqrt(3.0);
  TriangleSurface a;
  a.name = "A";
  a.x.resize(3, 3);
  a.x << 0, 0, 0, 1, 0, 0, 0.5, s3 / 2, 0;
  a.faces.resize(1, 3);
  a.faces << 0, 1, 2;
  TriangleSurface b;
  b.name = "B";
  b.x.resize(6, 3);
  b.x << 0, 0, -h, 1, 0, -h, 0.5, s3 / 2, -h,  // A's corners, below
      0.5, -1, -h, 1.5, s3 / 2, -h, -0.5, s3 / 2, -h;  // outer corners
  b.faces.resize(3, 3);
  b.faces << 0, 1, 3, 1, 2, 4, 2, 0, 5;
  const TriangleTree tb(b);
  const an::DirectedHausdorff r = an::directed_hausdorff(a, tb);
  const double r_in = 1 / (2 * s3), expected = std::sqrt(r_in * r_in + h * h);
  EXPECT_NEAR(an::vertex_hausdorff(a, tb), h, 1e-15);
  EXPECT_LE(r.value, expected + 1e-12);
  EXPECT_GE(r.value, expected - r.tolerance);
  EXPECT_GE(r.upper_bound, expected - 1e-12);
  EXPECT_LE(r.upper_bound, expected + r.tolerance);
  EXPECT_EQ(r.face, 0);
  EXPECT_LT((r.point - V3(0.5, r_in, 0)).norm(), 1e-4);
  EXPECT_GT(r.subdivisions, 0);
  EXPECT_FALSE(r.capped);
}

TEST(SurfaceDistance, SubdivisionCapKeepsTheBracket) {
  TriangleSurface a = grid(2, 2, [](double x, double y) { return 0.0; }, "A");
  TriangleSurface b = grid(9, 9, [](double x, double y) { return 0.1 * std::sin(9 * x) * std::cos(7 * y); }, "B");
  DistanceParams capped;
  capped.max_subdivisions = 3;
  const TriangleTree tb(b);
  const an::DirectedHausdorff c = an::directed_hausdorff(a, tb, capped), full = an::directed_hausdorff(a, tb);
  EXPECT_TRUE(c.capped);
  EXPECT_FALSE(full.capped);
  EXPECT_LE(c.value, full.upper_bound + 1e-15);
  EXPECT_GE(c.upper_bound, full.value - 1e-15);
}

TEST(SurfaceDistance, DegenerateInputNamesMeshAndElement) {
  TriangleSurface good = grid(1, 1, [](double, double) { return 0.0; }, "good.obj");
  auto message = [&](TriangleSurface bad) {
    try {
      an::surface_distance(good, bad);
    } catch (const loom::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  TriangleSurface empty;
  empty.name = "empty.obj";
  empty.x.resize(0, 3);
  empty.faces.resize(0, 3);
  EXPECT_NE(message(empty).find("mesh 'empty.obj': no vertices"), std::string::npos) << message(empty);
  TriangleSurface no_faces = good;
  no_faces.name = "nofaces.obj";
  no_faces.faces.resize(0, 3);
  EXPECT_NE(message(no_faces).find("'nofaces.obj': no faces"), std::string::npos) << message(no_faces);
  TriangleSurface nan = good;
  nan.name = "nan.obj";
  nan.x(2, 1) = std::nan("");
  EXPECT_NE(message(nan).find("'nan.obj': vertex 2 has a non-finite coordinate (nan)"), std::string::npos) << message(nan);
  TriangleSurface index = good;
  index.name = "index.obj";
  index.faces(1, 2) = 9;
  EXPECT_NE(message(index).find("'index.obj': face 1 names vertex 9 (the mesh has 4 vertices)"), std::string::npos)
      << message(index);
  index.faces(1, 2) = -1;
  EXPECT_NE(message(index).find("face 1 names vertex -1"), std::string::npos) << message(index);
  TriangleSurface cols = good;
  cols.name = "cols";
  cols.x.resize(4, 2);
  EXPECT_NE(message(cols).find("2 columns, expected 3"), std::string::npos) << message(cols);
}

TEST(SurfaceDistance, AnalysisCodeIsCgalFree) {
  // The distance code sees flat Eigen arrays only (no CGAL, no ClothMesh), like physics.
  const std::regex cgal(R"(#include\s*[<"](CGAL/|loom/core/cloth_mesh\.hpp|loom/remesh/))");
  int files = 0;
  for (const char* dir : {"/experiments/include/loom/experiments/analysis", "/experiments/src/analysis"})
    for (const auto& e : std::filesystem::directory_iterator(loom::test::source_dir() + dir)) {
      ++files;
      EXPECT_FALSE(std::regex_search(loom::test::read_file(e.path().string()), cgal)) << e.path();
    }
  EXPECT_GE(files, 4);
}
