// Bending kernel (METHOD.md §4): dihedral angle, Bridson gradients against finite differences,
// energy gradient, and the Gauss-Newton Hessian (exact at the rest angle, PSD everywhere).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "fd_support.hpp"
#include "loom/physics/energies/bending.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::rel_error;

namespace {
// Hinge along the x axis; `a` at (0.5, 1, 0) side; `b` rotated by `fold` about the edge.
bending::Vec12 folded_hinge(double fold) {
  bending::Vec12 x;
  x.segment<3>(0) = Eigen::Vector3d(0, 0, 0);
  x.segment<3>(3) = Eigen::Vector3d(1, 0, 0);
  x.segment<3>(6) = Eigen::Vector3d(0.5, 1, 0);
  x.segment<3>(9) = Eigen::Vector3d(0.4, -std::cos(fold), std::sin(fold));
  return x;
}

std::vector<bending::Vec12> random_hinges(std::mt19937_64& rng, int count) {
  std::vector<bending::Vec12> out;
  std::uniform_real_distribution<double> U(-1, 1);
  while (static_cast<int>(out.size()) < count) {
    bending::Vec12 x = folded_hinge(2.5 * U(rng));
    for (int i = 0; i < 12; ++i) x[i] += 0.2 * U(rng);
    // keep both faces well away from degenerate so θ is smooth
    Eigen::Vector3d e = x.segment<3>(3) - x.segment<3>(0);
    if (e.cross(x.segment<3>(6) - x.segment<3>(0)).norm() < 0.2) continue;
    if (e.cross(x.segment<3>(9) - x.segment<3>(0)).norm() < 0.2) continue;
    if (std::abs(bending::dihedral_angle(x)) > 2.8) continue;  // away from the ±π branch cut
    out.push_back(x);
  }
  return out;
}
}  // namespace

TEST(Bending, DihedralAngleOfAFlatAndAFoldedHinge) {
  EXPECT_NEAR(bending::dihedral_angle(folded_hinge(0.0)), 0.0, 1e-14);
  // folding b up by φ turns the normals by φ; the sign is fixed by the convention
  for (double phi : {0.3, 1.0, 2.0}) {
    EXPECT_NEAR(std::abs(bending::dihedral_angle(folded_hinge(phi))), phi, 1e-12);
    EXPECT_NEAR(bending::dihedral_angle(folded_hinge(phi)), -bending::dihedral_angle(folded_hinge(-phi)), 1e-12);
  }
}

TEST(Bending, AngleGradientMatchesFiniteDifferences) {
  const auto seed = loom::test::test_seed(77);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (const auto& x : random_hinges(rng, 20)) {
    const bending::Vec12 g = bending::angle_gradient(x);
    ASSERT_GT(g.norm(), 0.1) << "angle gradient trivially small";
    const bending::Vec12 g_fd = loom::test::fd_gradient<12>(bending::dihedral_angle, x, 1e-6);
    EXPECT_LT(rel_error(g, g_fd), 1e-6);
    // θ is invariant under translation and rotation: the gradient sums to zero
    Eigen::Vector3d sum = g.segment<3>(0) + g.segment<3>(3) + g.segment<3>(6) + g.segment<3>(9);
    EXPECT_LT(sum.norm(), 1e-10 * g.norm());
  }
}

TEST(Bending, EnergyGradientMatchesFiniteDifferences) {
  const auto seed = loom::test::test_seed(78);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const double kb = 2e-3, w = 1.7;
  for (const auto& x : random_hinges(rng, 20)) {
    const double rest = 0.3;
    auto W = [&](const bending::Vec12& y) { return bending::energy(y, rest, w, kb); };
    const bending::Vec12 g = bending::gradient(x, rest, w, kb);
    if (std::abs(bending::dihedral_angle(x) - rest) < 0.05) continue;
    ASSERT_GT(g.norm(), 1e-5) << "gradient trivially small";
    EXPECT_LT(rel_error(g, loom::test::fd_gradient<12>(W, x, 1e-6)), 1e-6);
  }
}

TEST(Bending, GaussNewtonHessianIsExactAtRestAngleAndPSD) {
  const auto seed = loom::test::test_seed(79);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const double kb = 2e-3, w = 1.7;
  for (const auto& x : random_hinges(rng, 20)) {
    const double rest = bending::dihedral_angle(x);  // at θ = θ̄ the dropped term vanishes
    auto G = [&](const bending::Vec12& y) { return bending::gradient(y, rest, w, kb); };
    const bending::Mat12 H = bending::hessian(x, rest, w, kb);
    ASSERT_GT(H.norm(), 1e-4) << "Hessian trivially small";
    EXPECT_LT(rel_error(H, loom::test::fd_jacobian<12>(G, x, 1e-6)), 1e-5);
    Eigen::SelfAdjointEigenSolver<bending::Mat12> eig(bending::hessian(x, rest + 0.5, w, kb));
    EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-12);
  }
}
