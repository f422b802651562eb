// Triangle colours: material size and anisotropy, and the blue-red-yellow mapping.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>

#include "loom/experiments/render/frame_renderer.hpp"
#include "loom/experiments/render/legend.hpp"
#include "loom/experiments/render/triangle_colour.hpp"
#include "test_support.hpp"

using namespace loom::experiments::render;
using Eigen::Vector2d;

TEST(RenderColour, SizeIsSqrtTwiceTheMaterialArea) {
  EXPECT_NEAR(material_triangle_size({0, 0}, {0.1, 0}, {0, 0.1}), 0.1, 1e-15);  // right isosceles, legs 0.1
  EXPECT_NEAR(material_triangle_size({0, 0}, {0, 0.1}, {0.1, 0}), 0.1, 1e-15);  // either winding
  EXPECT_NEAR(material_triangle_size({1, 1}, {1.4, 1}, {1, 1.1}), std::sqrt(0.04), 1e-12);
}

TEST(RenderColour, AnisotropyOfKnownTriangles) {
  const double h = std::sqrt(3.0) / 2.0;
  EXPECT_NEAR(material_triangle_anisotropy({0, 0}, {1, 0}, {0.5, h}), 1.0, 1e-12);  // equilateral
  EXPECT_NEAR(material_triangle_anisotropy({0, 0}, {1, 0}, {0, 1}), std::sqrt(3.0), 1e-12);
  // The equilateral triangle stretched by k along x has singular values k and 1.
  for (double k : {2.0, 5.0, 10.0})
    EXPECT_NEAR(material_triangle_anisotropy({0, 0}, {k, 0}, {0.5 * k, h}), k, 1e-9 * k);
  EXPECT_TRUE(std::isinf(material_triangle_anisotropy({0, 0}, {1, 0}, {2, 0})));  // degenerate
}

TEST(RenderColour, SizeAndAnisotropyAreInvariantUnderRigidMotionsAndAnisotropyUnderScale) {
  const auto seed = loom::test::test_seed(6061);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Vector2d a(U(rng), U(rng)), b(U(rng), U(rng)), c(U(rng), U(rng));
    if (std::abs((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x()) < 1e-3) continue;
    const Eigen::Rotation2Dd R(3.0 * U(rng));
    const Vector2d t(U(rng), U(rng));
    const double s = 0.01 + std::abs(U(rng));
    auto move = [&](const Vector2d& p) { return Vector2d(R * p + t); };
    EXPECT_NEAR(material_triangle_size(move(a), move(b), move(c)), material_triangle_size(a, b, c), 1e-9);
    const double an = material_triangle_anisotropy(a, b, c);
    EXPECT_GE(an, 1.0 - 1e-12);
    EXPECT_NEAR(material_triangle_anisotropy(move(a), move(b), move(c)), an, 1e-7 * an);
    EXPECT_NEAR(material_triangle_anisotropy(s * a, s * b, s * c), an, 1e-7 * an);
    // Relabelling the corners does not change the triangle.
    EXPECT_NEAR(material_triangle_anisotropy(b, c, a), an, 1e-7 * an);
  }
}

TEST(RenderColour, SmallerTrianglesAreRedderLargerBluer) {
  ColourScale s;
  s.size_min = 0.005, s.size_max = 0.2;
  Colour prev = triangle_colour(s.size_min * 0.5, 1.0, s);
  EXPECT_GT(prev.r, 0.9);
  EXPECT_LT(prev.b, 0.3);
  for (int i = 1; i <= 40; ++i) {
    const double size = s.size_min * std::pow(s.size_max * 2 / s.size_min, i / 40.0);  // ascending
    const Colour c = triangle_colour(size, 1.0, s);
    EXPECT_LE(c.r, prev.r + 1e-12) << size;
    EXPECT_GE(c.b, prev.b - 1e-12) << size;
    if (size > s.size_min && size < s.size_max) {
      EXPECT_LT(c.r - c.b, prev.r - prev.b) << size;  // strictly
    }
    prev = c;
  }
  EXPECT_GT(prev.b, 0.9);  // beyond size_max: blue
  EXPECT_LT(prev.r, 0.3);
  EXPECT_DOUBLE_EQ(size_coordinate(std::sqrt(s.size_min * s.size_max), s), 0.5);  // log scale midpoint
}

TEST(RenderColour, StrongAnisotropyPullsTowardYellowMonotonically) {
  ColourScale s;
  EXPECT_EQ(anisotropy_weight(1.0, s), 0.0);
  EXPECT_EQ(anisotropy_weight(std::sqrt(3.0), s), 0.0);  // grid triangles stay untinted
  EXPECT_DOUBLE_EQ(anisotropy_weight(s.anisotropy_full, s), s.yellow_max);
  EXPECT_DOUBLE_EQ(anisotropy_weight(100.0, s), s.yellow_max);
  double prev = 0.0;
  for (double a = 1.0; a < 10.0; a += 0.25) {
    const double w = anisotropy_weight(a, s);
    EXPECT_GE(w, prev);
    prev = w;
  }
  const Colour iso = triangle_colour(0.05, 1.0, s), aniso = triangle_colour(0.05, 8.0, s);
  const Colour y = anisotropy_yellow();
  auto dist = [](const Colour& a, const Colour& b) { return std::hypot(a.r - b.r, a.g - b.g, a.b - b.b); };
  EXPECT_LT(dist(aniso, y), 0.5 * dist(iso, y));
  EXPECT_GT(aniso.g, iso.g + 0.3);  // yellow adds green, which the size ramp never has much of
}

TEST(RenderColour, FrameColoursFollowTheMaterialTriangles) {
  loom::core::TriangleSoup soup;
  soup.x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.01, 0, 0}, {0, 0.01, 0}};
  soup.u = {{0, 0}, {0.2, 0}, {0, 0.2}, {0.005, 0}, {0, 0.005}};  // u, not x, decides
  soup.tris = {{0, 1, 2}, {0, 3, 4}};
  ColourScale s;
  s.size_min = 0.005, s.size_max = 0.2;
  const auto c = cloth_triangle_colours(soup, s);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_GT(c[0].b, c[0].r);  // 0.2 m: blue
  EXPECT_GT(c[1].r, c[1].b);  // 5 mm: red
  const auto [lo, hi] = material_size_range({FrameGeometry{0, soup, {}}});
  EXPECT_NEAR(lo, 0.005, 1e-12);
  EXPECT_NEAR(hi, 0.2, 1e-12);
}

TEST(RenderLegend, TicksAscendInsideTheRangeWithBothEnds) {
  ColourScale s;
  s.size_min = 0.005, s.size_max = 0.2;
  const auto t = legend_ticks(s);
  ASSERT_GE(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t.front(), 0.005);
  EXPECT_DOUBLE_EQ(t.back(), 0.2);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_LT(t[i - 1], t[i]);
  EXPECT_EQ(format_length(0.005), "5 mm");
  EXPECT_EQ(format_length(0.02), "2 cm");
  EXPECT_EQ(format_length(1.5), "1.5 m");
}
