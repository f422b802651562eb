// Stretching kernel (METHOD.md §4): finite-difference checks of gradient and Hessian on random,
// stretched, compressed and nearly degenerate triangles; PSD projection.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "fd_support.hpp"
#include "loom/physics/energies/stretching.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::rel_error;

namespace {
const stretching::Stiffness kStiff{5000, 1000, 4000, 1500};
}

TEST(Stretching, RestShapeHasZeroEnergyAndGradient) {
  Eigen::Vector2d u0(0, 0), u1(1, 0.2), u2(0.1, 0.8);
  Eigen::Matrix2d beta;
  double A;
  ASSERT_TRUE(stretching::rest_data(u0, u1, u2, beta, A));
  EXPECT_NEAR(A, 0.5 * (1 * 0.8 - 0.2 * 0.1), 1e-15);
  stretching::Vec9 x;
  x << 0, 0, 0, 1, 0.2, 0, 0.1, 0.8, 0;
  EXPECT_NEAR(stretching::energy(x, beta, A, kStiff), 0.0, 1e-20);
  EXPECT_LT(stretching::gradient(x, beta, A, kStiff).norm(), 1e-10);
  EXPECT_FALSE(stretching::rest_data(u0, u2, u1, beta, A)) << "clockwise rest triangle must be refused";
}

TEST(Stretching, UniaxialStretchMatchesClosedForm) {
  // warp stretch by s: E00 = (s²-1)/2, others 0, W = A k0 E00² / 2
  Eigen::Vector2d u0(0, 0), u1(1, 0), u2(0, 1);
  Eigen::Matrix2d beta;
  double A;
  ASSERT_TRUE(stretching::rest_data(u0, u1, u2, beta, A));
  const double s = 1.1;
  stretching::Vec9 x;
  x << 0, 0, 0, s, 0, 0, 0, 1, 0;
  const double E00 = 0.5 * (s * s - 1);
  EXPECT_NEAR(stretching::energy(x, beta, A, kStiff), 0.5 * A * kStiff.k0 * E00 * E00, 1e-12);
}

TEST(Stretching, GradientAndHessianMatchFiniteDifferences) {
  const auto seed = loom::test::test_seed(1234);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (const auto& c : loom::test::triangle_cases(rng, 5)) {
    Eigen::Matrix2d beta;
    double A;
    ASSERT_TRUE(stretching::rest_data(c.u0, c.u1, c.u2, beta, A));
    auto W = [&](const stretching::Vec9& x) { return stretching::energy(x, beta, A, kStiff); };
    auto G = [&](const stretching::Vec9& x) { return stretching::gradient(x, beta, A, kStiff); };
    const stretching::Vec9 g = G(c.x);
    ASSERT_GT(g.norm(), 1.0) << c.kind << ": gradient trivially small, the test would prove nothing";
    const stretching::Vec9 g_fd = loom::test::fd_gradient<9>(W, c.x, 1e-6);
    EXPECT_LT(rel_error(g, g_fd), 1e-6) << c.kind;
    const stretching::Mat9 H = stretching::hessian(c.x, beta, A, kStiff, false);
    const stretching::Mat9 H_fd = loom::test::fd_jacobian<9>(G, c.x, 1e-6);
    EXPECT_LT(rel_error(H, H_fd), 1e-6) << c.kind;
    EXPECT_LT((H - H.transpose()).norm(), 1e-9 * H.norm()) << c.kind;
  }
}

TEST(Stretching, ProjectedHessianIsPositiveSemidefinite) {
  const auto seed = loom::test::test_seed(99);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  int indefinite = 0;
  for (const auto& c : loom::test::triangle_cases(rng, 5)) {
    Eigen::Matrix2d beta;
    double A;
    ASSERT_TRUE(stretching::rest_data(c.u0, c.u1, c.u2, beta, A));
    const stretching::Mat9 H = stretching::hessian(c.x, beta, A, kStiff, false);
    const stretching::Mat9 P = stretching::hessian(c.x, beta, A, kStiff, true);
    Eigen::SelfAdjointEigenSolver<stretching::Mat9> eh(H), ep(P);
    if (eh.eigenvalues().minCoeff() < -1e-6 * H.norm()) ++indefinite;
    EXPECT_GE(ep.eigenvalues().minCoeff(), -1e-9 * P.norm()) << c.kind;
    // projection leaves a PSD Hessian unchanged
    if (eh.eigenvalues().minCoeff() >= 0) {
      EXPECT_LT((P - H).norm(), 1e-9 * H.norm()) << c.kind;
    }
  }
  EXPECT_GT(indefinite, 0) << "compressed cases should produce indefinite Hessians to project";
}
