// Principal stretches and their gradients (supplement §2, eq. 27) against finite differences;
// strain limiting of a single face.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "fd_support.hpp"
#include "loom/physics/energies/stretching.hpp"
#include "loom/physics/strain_limiting.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;

namespace {
void check_gradient(const loom::test::TriangleCase& c, double h, double tol) {
  Eigen::Matrix2d beta;
  double A;
  ASSERT_TRUE(stretching::rest_data(c.u0, c.u1, c.u2, beta, A));
  Eigen::Vector2d d;
  Eigen::Matrix<double, 9, 2> grad;
  principal_stretch::evaluate(c.x, beta, d, &grad);
  for (int k = 0; k < 2; ++k) {
    auto dk = [&](const Eigen::Matrix<double, 9, 1>& y) {
      Eigen::Vector2d e;
      principal_stretch::evaluate(y, beta, e, nullptr);
      return e[k];
    };
    ASSERT_GT(grad.col(k).norm(), 0.1) << c.kind << ": gradient trivially small";
    Eigen::Matrix<double, 9, 1> g = grad.col(k);
    EXPECT_LT(loom::test::rel_error(g, loom::test::fd_gradient<9>(dk, c.x, h)), tol)
        << c.kind << " k=" << k << " d=" << d.transpose();
  }
}
}  // namespace

TEST(PrincipalStretch, SingularValuesOfAScaledTriangle) {
  Eigen::Matrix2d beta;
  double A;
  ASSERT_TRUE(stretching::rest_data({0, 0}, {1, 0}, {0, 1}, beta, A));
  Eigen::Matrix<double, 9, 1> x;
  x << 0, 0, 0, 1.3, 0, 0, 0, 0, 0.9;  // warp 1.3, weft 0.9 (in the xz plane)
  Eigen::Vector2d d;
  principal_stretch::evaluate(x, beta, d, nullptr);
  EXPECT_NEAR(d[0], 1.3, 1e-14);
  EXPECT_NEAR(d[1], 0.9, 1e-14);
}

TEST(PrincipalStretch, GradientMatchesFiniteDifferences) {
  const auto seed = loom::test::test_seed(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (const auto& c : loom::test::triangle_cases(rng, 5)) check_gradient(c, 1e-7, 1e-5);
}

TEST(PrincipalStretch, GradientWithNearlyEqualSingularValues) {
  const auto seed = loom::test::test_seed(32);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 10; ++trial) {
    // a rotated, uniformly scaled copy of the rest triangle with a tiny anisotropy: d1 - d0 ~ 1e-4
    Eigen::Vector2d u0(U(rng), U(rng)), u1 = u0 + Eigen::Vector2d(1, 0.1 * U(rng)),
        u2 = u0 + Eigen::Vector2d(0.1 * U(rng), 1);
    Eigen::Matrix3d R(Eigen::HouseholderQR<Eigen::Matrix3d>(loom::test::random_matrix<Eigen::Matrix3d>(rng)).householderQ());
    const double s = 1.0 + 0.1 * U(rng), gap = 1e-4;
    Eigen::Matrix<double, 9, 1> x;
    const Eigen::Vector2d us[3] = {u0, u1, u2};
    for (int k = 0; k < 3; ++k) x.segment<3>(3 * k) = R * Eigen::Vector3d(s * (1 + gap) * us[k].x(), s * us[k].y(), 0);
    loom::test::TriangleCase c{"near-equal singular values", u0, u1, u2, x};
    // the step must be well below the gap for d_k to be smooth over the stencil
    check_gradient(c, 1e-9, 1e-4);
  }
}

TEST(StrainLimiting, OneStretchedFaceEndsWithinTheLimits) {
  Material mat;
  mat.strain_limits.enabled = true;
  mat.strain_limits.min = 0.95;
  mat.strain_limits.max = 1.05;
  State s = loom::test::sheet_state(1, 1, 1.0, 1.0, mat);
  for (int i = 0; i < s.num_vertices(); ++i) s.x(i, 0) *= 1.3, s.x(i, 1) *= 1.1;  // warp 1.3, weft 1.1
  s.x.row(0) += Eigen::RowVector3d(0, 0, 0.2);
  ASSERT_GT(principal_stretch_range(s)[1], 1.05);
  ConstraintSolverParams p;
  p.tolerance = 1e-8;
  ConstraintReport r = limit_strain(s, 0.01, p);
  EXPECT_TRUE(r.converged) << r.outer_iterations << " " << r.inner_iterations << " " << r.violation;
  Eigen::Vector2d range = principal_stretch_range(s);
  EXPECT_LE(range[1], 1.05 + 1e-6);
  EXPECT_GE(range[0], 0.95 - 1e-6);
  EXPECT_NEAR(range[1], 1.05, 1e-4) << "the projection should stop at the limit, not overshoot";
}

TEST(StrainLimiting, PinnedVerticesDoNotMove) {
  Material mat;
  mat.strain_limits.enabled = true;
  State s = loom::test::sheet_state(2, 1, 1.0, 0.5, mat);
  s.pinned[0] = s.pinned[3] = 1;  // the left column (vertices 0 and 3)
  for (int i = 0; i < s.num_vertices(); ++i) s.x(i, 0) *= 1.4;
  const MatX3 before = s.x;
  ConstraintSolverParams p;
  ConstraintReport r = limit_strain(s, 0.01, p);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(s.x.row(0), before.row(0));
  EXPECT_EQ(s.x.row(3), before.row(3));
  EXPECT_LE(principal_stretch_range(s)[1], mat.strain_limits.max + 1e-5);
}
