// Assembly of all energies (METHOD.md §4): assembled gradient and Hessian against finite
// differences, internal forces summing to zero, the sparsity pattern reused across steps.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "fd_support.hpp"
#include "loom/physics/assembly.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::flat;
using loom::test::unflat;

namespace {
Material test_material() {
  Material m;
  m.k0 = 500, m.k1 = 100, m.k2 = 400, m.k3 = 150, m.bending = 1e-2;
  return m;
}

ExternalForces test_forces(const State& s) {
  ExternalForces ext;
  ext.gravity = Eigen::Vector3d(0.3, -0.2, -9.8);
  ext.handle_vertices = {0, s.num_vertices() - 1};
  ext.handle_targets = MatX3(2, 3);
  ext.handle_targets << 0.1, -0.05, 0.02, 1.05, 1.1, -0.1;
  ext.handle_stiffness = 50;
  return ext;
}

double total_energy(State s, const Eigen::VectorXd& x, const ExternalForces& ext, EnergyTerms t) {
  unflat(x, s.x);
  AssemblyOptions opt;
  opt.terms = t;
  AssemblyResult r;
  assemble(s, ext, opt, nullptr, r);
  return r.potential_energy();
}

Eigen::VectorXd total_force(State s, const Eigen::VectorXd& x, const ExternalForces& ext, EnergyTerms t) {
  unflat(x, s.x);
  AssemblyOptions opt;
  opt.terms = t;
  AssemblyResult r;
  assemble(s, ext, opt, nullptr, r);
  return r.force;
}

Eigen::MatrixXd dense_hessian(State& s, const ExternalForces& ext, EnergyTerms t, bool project) {
  SystemMatrix M;
  AssemblyOptions opt;
  opt.terms = t;
  opt.project_psd = project;
  AssemblyResult r;
  assemble(s, ext, opt, &M, r);
  return Eigen::MatrixXd(M.matrix());
}

Eigen::MatrixXd fd_hessian(State& s, const ExternalForces& ext, EnergyTerms t, double h) {
  Eigen::VectorXd x = flat(s.x);
  Eigen::MatrixXd H(x.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd a = x, b = x;
    a[i] += h, b[i] -= h;
    H.col(i) = -(total_force(s, a, ext, t) - total_force(s, b, ext, t)) / (2 * h);
  }
  return H;
}
}  // namespace

TEST(Assembly, AssembledGradientMatchesFiniteDifferences) {
  const auto seed = loom::test::test_seed(2024);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  State s = loom::test::sheet_state(4, 3, 1.0, 0.8, test_material());
  loom::test::jiggle(s, rng, 0.08);
  const ExternalForces ext = test_forces(s);
  for (int term = 0; term < 5; ++term) {
    EnergyTerms t{term == 0, term == 1, term == 2, false, term == 3};
    if (term == 4) t = EnergyTerms{true, true, true, false, true};
    const Eigen::VectorXd x = flat(s.x);
    const Eigen::VectorXd f = total_force(s, x, ext, t);
    ASSERT_GT(f.norm(), 1e-3) << "term " << term << ": force trivially small";
    Eigen::VectorXd g_fd(x.size());
    for (int i = 0; i < x.size(); ++i) {
      Eigen::VectorXd a = x, b = x;
      a[i] += 1e-6, b[i] -= 1e-6;
      g_fd[i] = (total_energy(s, a, ext, t) - total_energy(s, b, ext, t)) / 2e-6;
    }
    EXPECT_LT(loom::test::rel_error(-f, g_fd), 1e-6) << "term " << term;
  }
}

TEST(Assembly, AssembledHessianMatchesFiniteDifferences) {
  const auto seed = loom::test::test_seed(2025);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  State s = loom::test::sheet_state(3, 3, 1.0, 1.0, test_material());
  loom::test::jiggle(s, rng, 0.08);
  const ExternalForces ext = test_forces(s);
  // stretching + gravity + handles: exact Hessians
  EnergyTerms t{true, false, true, false, true};
  Eigen::MatrixXd H = dense_hessian(s, ext, t, false);
  ASSERT_GT(H.norm(), 1.0);
  EXPECT_LT(loom::test::rel_error(H, fd_hessian(s, ext, t, 1e-6)), 1e-6);
  // bending: the Gauss-Newton Hessian is exact at the rest angles
  rebuild_rest_data(s, /*rest_angles_from_world=*/true);
  EnergyTerms tb{false, true, false, false, false};
  Eigen::MatrixXd Hb = dense_hessian(s, ext, tb, false);
  ASSERT_GT(Hb.norm(), 1e-4);
  EXPECT_LT(loom::test::rel_error(Hb, fd_hessian(s, ext, tb, 1e-6)), 1e-5);
}

TEST(Assembly, ProjectedAssembledHessianIsPositiveSemidefinite) {
  const auto seed = loom::test::test_seed(2026);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  State s = loom::test::sheet_state(3, 3, 1.0, 1.0, test_material());
  loom::test::jiggle(s, rng, 0.1);
  for (int i = 0; i < s.num_vertices(); ++i) s.x.row(i) *= 0.8;  // compressed: indefinite terms
  EnergyTerms t{true, true, false, false, false};
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> raw(dense_hessian(s, {}, t, false));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> proj(dense_hessian(s, {}, t, true));
  EXPECT_LT(raw.eigenvalues().minCoeff(), -1e-3) << "case should be indefinite before projection";
  EXPECT_GE(proj.eigenvalues().minCoeff(), -1e-9 * proj.eigenvalues().cwiseAbs().maxCoeff());
}

TEST(Assembly, InternalForcesSumToZeroAndExertNoTorque) {
  const auto seed = loom::test::test_seed(2027);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  State s = loom::test::sheet_state(5, 4, 1.0, 1.0, test_material());
  loom::test::jiggle(s, rng, 0.1);
  AssemblyOptions opt;
  opt.terms = EnergyTerms{true, true, false, false, false};
  AssemblyResult r;
  assemble(s, {}, opt, nullptr, r);
  ASSERT_GT(r.force.norm(), 1.0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  for (int i = 0; i < s.num_vertices(); ++i) {
    Eigen::Vector3d fi = r.force.segment<3>(3 * i);
    sum += fi;
    torque += Eigen::Vector3d(s.x.row(i)).cross(fi);
  }
  EXPECT_LT(sum.norm(), 1e-10 * r.force.norm());
  EXPECT_LT(torque.norm(), 1e-10 * r.force.norm());
}

TEST(Assembly, WindPushesAlongTheNormalAndDragsTangentially) {
  State s = loom::test::sheet_state(2, 2);
  ExternalForces ext;
  ext.wind.velocity = Eigen::Vector3d(0.5, 0, 2.0);
  ext.wind.density = 1.2;
  ext.wind.drag = 0.3;
  AssemblyOptions opt;
  opt.terms = EnergyTerms{false, false, false, true, false};
  AssemblyResult r;
  assemble(s, ext, opt, nullptr, r);
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int i = 0; i < s.num_vertices(); ++i) total += r.force.segment<3>(3 * i);
  // flat unit sheet at rest: ρ A |v_n| v_n n + drag A v_t with A = 1
  EXPECT_NEAR(total.z(), 1.2 * 2.0 * 2.0, 1e-12);
  EXPECT_NEAR(total.x(), 0.3 * 0.5, 1e-12);
  EXPECT_NEAR(total.y(), 0.0, 1e-12);
}

TEST(Assembly, SparsityPatternIsBuiltOncePerTopology) {
  State s = loom::test::sheet_state(4, 4, 1.0, 1.0, test_material());
  SystemMatrix M;
  AssemblyOptions opt;
  AssemblyResult r;
  for (int k = 0; k < 3; ++k) {
    s.x(5, 2) += 0.01;
    assemble(s, {}, opt, &M, r);
  }
  EXPECT_EQ(M.pattern_builds(), 1);
  const auto nnz = M.matrix().nonZeros();
  rebuild_rest_data(s);  // a topology change (as after a remesh)
  assemble(s, {}, opt, &M, r);
  EXPECT_EQ(M.pattern_builds(), 2);
  EXPECT_EQ(M.matrix().nonZeros(), nnz);
  // a reused pattern (values re-zeroed each step) gives the same matrix as a fresh one
  s.x(7, 0) += 0.02;
  assemble(s, {}, opt, &M, r);
  SystemMatrix fresh;
  assemble(s, {}, opt, &fresh, r);
  Eigen::MatrixXd dense = Eigen::MatrixXd(M.matrix());
  ASSERT_GT(dense.norm(), 1.0);
  EXPECT_EQ((dense - Eigen::MatrixXd(fresh.matrix())).norm(), 0.0);
  EXPECT_LT((dense - dense.transpose()).norm(), 1e-12 * dense.norm());
}
