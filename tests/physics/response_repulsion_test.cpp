// Repulsion penalty and friction: finite-difference checks of force and Hessian, PSD Hessian,
// zero outside the thickness, and friction never more than stops the sliding.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "loom/physics/response/repulsion.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using namespace loom::physics::response;

namespace {
RepulsionPair random_pair(std::mt19937_64& rng, bool with_obstacle) {
  std::uniform_real_distribution<double> U(-1, 1);
  RepulsionPair p;
  double b1 = 0.2 + 0.3 * (U(rng) + 1) / 2, b2 = 0.2 + 0.3 * (U(rng) + 1) / 2;
  p.w = {1.0, -(1 - b1 - b2), -b1, -b2};
  p.cloth = {0, 1, 2, 3};
  if (with_obstacle) p.cloth = {0, -1, -1, -1}, p.fixed = -0.003;
  p.n = Eigen::Vector3d(U(rng), U(rng), 1).normalized();
  return p;
}
}  // namespace

TEST(Repulsion, ForceAndHessianMatchFiniteDifferences) {
  const auto seed = loom::test::test_seed(11);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  const double k = 1e3, d = 0.01, h = 1e-7;
  for (int trial = 0; trial < 20; ++trial) {
    RepulsionPair p = random_pair(rng, trial % 2 == 1);
    MatX3 x(4, 3);
    for (int i = 0; i < 4; ++i) x.row(i) = 0.004 * Eigen::RowVector3d(U(rng), U(rng), U(rng));
    Eigen::VectorXd f = Eigen::VectorXd::Zero(12);
    Eigen::Matrix<double, 12, 12> H;
    double E = repulsion_energy(p, x, k, d, &f, &H);
    ASSERT_GT(E, 0) << "trial " << trial << " is outside the thickness";
    ASSERT_GT(f.norm(), 1e-6);  // not trivially zero
    for (int i = 0; i < 12; ++i) {
      MatX3 xp = x, xm = x;
      xp(i / 3, i % 3) += h;
      xm(i / 3, i % 3) -= h;
      Eigen::VectorXd fp = Eigen::VectorXd::Zero(12), fm = Eigen::VectorXd::Zero(12);
      double Ep = repulsion_energy(p, xp, k, d, &fp, nullptr), Em = repulsion_energy(p, xm, k, d, &fm, nullptr);
      EXPECT_NEAR(-(Ep - Em) / (2 * h), f[i], 1e-6 * (1 + f.norm())) << "trial " << trial << " dof " << i;
      Eigen::VectorXd col = -(fp - fm) / (2 * h);
      for (int j = 0; j < 12; ++j) EXPECT_NEAR(col[j], H(j, i), 1e-4 * (1 + H.norm())) << "H " << j << "," << i;
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> es(H);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9 * H.norm());
  }
}

TEST(Repulsion, NothingOutsideTheThickness) {
  RepulsionPair p;
  p.cloth = {0, -1, -1, -1};
  p.w = {1, -1, 0, 0};
  p.n = Eigen::Vector3d::UnitZ();
  MatX3 x = MatX3::Zero(1, 3);
  x(0, 2) = 0.02;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(repulsion_energy(p, x, 1e3, 0.01, &f, nullptr), 0.0);
  EXPECT_EQ(f.norm(), 0.0);
  x(0, 2) = 0.005;  // inside: pushed along +n
  EXPECT_GT(repulsion_energy(p, x, 1e3, 0.01, &f, nullptr), 0.0);
  EXPECT_GT(f[2], 0.0);
}

TEST(Repulsion, FrictionIsCappedToStopTheSlide) {
  State s;
  s.x = MatX3::Zero(1, 3);
  s.x(0, 2) = 0.001;
  s.v = MatX3::Zero(1, 3);
  s.v(0, 0) = 1e-3;  // slow slide: Coulomb would reverse it in one step without the cap
  s.mass = Eigen::VectorXd::Constant(1, 0.01);
  s.pinned = {0};
  RepulsionPair p;
  p.cloth = {0, -1, -1, -1};
  p.w = {1, -1, 0, 0};
  p.friction = 0.3;
  const double dt = 0.005;
  double c = friction_coefficient(p, s.x, s, 1e3, 0.01, dt, 1e-6);
  EXPECT_GT(c, 0);
  EXPECT_LE(c * dt, s.mass[0] * (1 + 1e-12));  // impulse c v dt <= m v
  p.friction = 0;
  EXPECT_EQ(friction_coefficient(p, s.x, s, 1e3, 0.01, dt, 1e-6), 0.0);
}
