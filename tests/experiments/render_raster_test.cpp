// The rasteriser and the camera: coverage of a known triangle, depth order, framing.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/experiments/render/camera.hpp"
#include "loom/experiments/render/rasterizer.hpp"
#include "test_support.hpp"

using namespace loom::experiments::render;

namespace {

// Eye at z = 10 looking down -z; world (x, y) at z = 0 lands on pixel (50 + 10x, 50 - 10y).
Camera top_camera() {
  Camera c;
  c.eye = {0, 0, 10};
  c.forward = {0, 0, -1};
  c.right = {1, 0, 0};
  c.up = {0, 1, 0};
  c.focal_px = 100;
  c.cx = c.cy = 50;
  return c;
}

// Signed distance (pixels) of q inside the screen triangle (a, b, c): > 0 inside.
double inside_margin(const Eigen::Vector2d& q, const Eigen::Vector2d* s) {
  double m = 1e9;
  const double orient = (s[1] - s[0]).x() * (s[2] - s[0]).y() - (s[1] - s[0]).y() * (s[2] - s[0]).x();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d a = s[i], b = s[(i + 1) % 3];
    const double cross = (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x();
    m = std::min(m, (orient > 0 ? cross : -cross) / (b - a).norm());
  }
  return m;
}

bool is(const Image& img, int x, int y, const Colour& c) {
  const auto* p = img.pixel(x, y);
  return std::abs(p[0] - c.r * 255) < 1 && std::abs(p[1] - c.g * 255) < 1 && std::abs(p[2] - c.b * 255) < 1;
}

}  // namespace

TEST(RenderRaster, TriangleCoversExactlyThePixelsInsideIt) {
  const Camera cam = top_camera();
  for (bool flip : {false, true}) {  // both windings are drawn (two-sided)
    Framebuffer fb(100, 100, {1, 1, 1});
    Eigen::Vector3d a(-2, -2, 0), b(2, -2, 0), c(0, 2.5, 0);
    if (flip) std::swap(a, b);
    const long n = rasterize_triangle(fb, cam, a, b, c, {1, 0, 0});
    const Eigen::Vector2d s[3] = {cam.project(a).head<2>(), cam.project(b).head<2>(), cam.project(c).head<2>()};
    long expected_inside = 0, mismatches = 0;
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 100; ++x) {
        const double m = inside_margin({x + 0.5, y + 0.5}, s);
        const bool red = is(fb.image(), x, y, {1, 0, 0});
        if (m > 1e-9) ++expected_inside;
        if ((m > 1e-6 && !red) || (m < -1e-6 && red)) ++mismatches;
      }
    EXPECT_EQ(mismatches, 0);
    // Area of the screen triangle: 40 px base, 45 px height -> 900 px.
    EXPECT_NEAR(static_cast<double>(n), 900.0, 45.0);
    EXPECT_NEAR(static_cast<double>(n), static_cast<double>(expected_inside), 40.0);
    EXPECT_TRUE(is(fb.image(), 50, 55, {1, 0, 0}));  // centroid region
    EXPECT_TRUE(is(fb.image(), 5, 5, {1, 1, 1}));    // far corner untouched
  }
}

TEST(RenderRaster, NearerTriangleWinsInEitherDrawingOrder) {
  const Camera cam = top_camera();
  const Colour near_c{0, 0, 1}, far_c{0, 1, 0};
  for (bool near_first : {false, true}) {
    Framebuffer fb(100, 100, {1, 1, 1});
    auto draw_far = [&] { rasterize_triangle(fb, cam, {-3, -3, 0}, {3, -3, 0}, {0, 3, 0}, far_c); };
    auto draw_near = [&] { rasterize_triangle(fb, cam, {-1, -1, 2}, {1, -1, 2}, {0, 1, 2}, near_c); };
    if (near_first) draw_near(), draw_far();
    else draw_far(), draw_near();
    EXPECT_TRUE(is(fb.image(), 50, 50, near_c)) << "near_first=" << near_first;
    EXPECT_TRUE(is(fb.image(), 50, 70, far_c)) << "near_first=" << near_first;  // outside the near one
    // The depth buffer holds 1/depth: 1/8 for the near triangle, 1/10 for the far one.
    EXPECT_NEAR(fb.inverse_depth(50, 50), 1.0 / 8.0, 1e-6);
    EXPECT_NEAR(fb.inverse_depth(50, 70), 1.0 / 10.0, 1e-6);
    EXPECT_EQ(fb.inverse_depth(2, 2), 0.0f);
  }
}

TEST(RenderRaster, IntersectingTrianglesSplitAtTheirCrossing) {
  // A tilted triangle crosses a flat one: per-pixel depth decides, so each wins on one side.
  const Camera cam = top_camera();
  Framebuffer fb(100, 100, {1, 1, 1});
  rasterize_triangle(fb, cam, {-4, -4, 0}, {4, -4, 0}, {0, 4, 0}, {0, 1, 0});
  rasterize_triangle(fb, cam, {-4, -2, -1}, {4, -2, -1}, {0, 2, 1}, {0, 0, 1});  // z from -1 to 1 along y
  EXPECT_TRUE(is(fb.image(), 50, 60, {0, 1, 0}));  // y < 0: tilted one is below
  EXPECT_TRUE(is(fb.image(), 50, 35, {0, 0, 1}));  // y > 0: tilted one is above
}

TEST(RenderRaster, WireframeDarkensEdgesNotInteriors) {
  const Camera cam = top_camera();
  Framebuffer fb(100, 100, {1, 1, 1});
  WireStyle wire{2.0, {0, 0, 0}, 1.0};
  rasterize_triangle(fb, cam, {-4, -4, 0}, {4, -4, 0}, {0, 4, 0}, {1, 0, 0}, wire);
  EXPECT_TRUE(is(fb.image(), 50, 60, {1, 0, 0}));  // interior keeps its colour
  const auto* edge = fb.image().pixel(50, 89);      // just inside the bottom edge (y = 90)
  EXPECT_LT(edge[0], 128);
}

TEST(RenderRaster, TrianglesBehindTheEyeAreSkipped) {
  const Camera cam = top_camera();
  Framebuffer fb(100, 100, {1, 1, 1});
  EXPECT_EQ(rasterize_triangle(fb, cam, {-1, -1, 11}, {1, -1, 11}, {0, 1, 11}, {1, 0, 0}), 0);
  EXPECT_EQ(rasterize_triangle(fb, cam, {-1, -1, 0}, {1, -1, 0}, {0, 1, 20}, {1, 0, 0}), 0);
}

TEST(RenderCamera, FramedBoxCornersLandInsideTheViewportForRandomViews) {
  const auto seed = loom::test::test_seed(606);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Bounds b;
    const Eigen::Vector3d lo(U(rng), U(rng), U(rng));
    b.add(lo);
    b.add(lo + Eigen::Vector3d(0.1 + std::abs(U(rng)), 0.1 + std::abs(U(rng)), 0.01 + std::abs(U(rng))));
    CameraParams cp;
    cp.view = Eigen::Vector3d(U(rng), U(rng), U(rng));
    if (cp.view.norm() < 0.1) continue;
    const int w = 200 + trial * 7, h = 150 + trial * 3;
    const Camera cam = frame_camera(b, cp, w, h);
    double widest = 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(), (k & 4) ? b.hi.z() : b.lo.z());
      const Eigen::Vector3d s = cam.project(c);
      EXPECT_GT(s.z(), 0.0);
      EXPECT_GE(s.x(), -1e-6);
      EXPECT_LE(s.x(), w + 1e-6);
      EXPECT_GE(s.y(), -1e-6);
      EXPECT_LE(s.y(), h + 1e-6);
      widest = std::max({widest, std::abs(s.x() - 0.5 * w) / (0.5 * w), std::abs(s.y() - 0.5 * h) / (0.5 * h)});
    }
    // Tight: some corner reaches the frame edge up to the margin (or the sphere bound applies).
    EXPECT_GT(widest, 0.5);
  }
}

TEST(RenderCamera, RejectsZeroViewAndEmptyBounds) {
  Bounds b;
  CameraParams cp;
  EXPECT_THROW(frame_camera(b, cp, 100, 100), loom::Error);
  b.add(Eigen::Vector3d(0, 0, 0));
  b.add(Eigen::Vector3d(1, 1, 1));
  cp.view = Eigen::Vector3d::Zero();
  try {
    frame_camera(b, cp, 100, 100);
    FAIL() << "zero view accepted";
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("view direction"), std::string::npos) << e.what();
  }
  // Looking straight down the up axis still gives an orthonormal frame.
  cp.view = Eigen::Vector3d::UnitZ();
  const Camera c = frame_camera(b, cp, 100, 100);
  EXPECT_NEAR(c.right.dot(c.up), 0.0, 1e-12);
  EXPECT_NEAR(c.right.norm(), 1.0, 1e-12);
}
