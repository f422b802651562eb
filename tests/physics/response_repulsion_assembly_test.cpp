// Repulsion and friction in the assembly (METHOD.md §5): assembled force and Hessian of the
// penalty against finite differences, the system matrix symmetric PSD with self pairs whose
// vertices are outside the fixed sparsity pattern (and the pattern unchanged), the exact H v
// product, and the friction damping force -C v opposing the slip.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <random>

#include "fd_support.hpp"
#include "loom/physics/assembly.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::flat;
using loom::test::unflat;

namespace {
constexpr double kThickness = 0.005, kStiffness = 1e3, kD = 2 * kThickness;

// A cloth-obstacle pair of vertex i against a plane below it (normal n), violation d/2.
response::RepulsionPair obstacle_pair(const State& s, int i, const Eigen::Vector3d& n) {
  response::RepulsionPair p;
  p.cloth = {i, -1, -1, -1};
  p.w = {1, -0.3, -0.3, -0.4};
  p.n = n.normalized();
  p.fixed = 0.5 * kD - p.n.dot(s.x.row(i).transpose());
  p.fixed_velocity = Eigen::Vector3d(0.01, -0.02, 0.0);
  p.friction = 0.3;
  return p;
}

// A self pair of vertex i against face (a, b, c) (distant: off the sparsity pattern), with its
// normal tilted so that the separation is d/2.
response::RepulsionPair self_pair(const State& s, int i, int a, int b, int c, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.2, 0.4);
  const double b1 = U(rng), b2 = U(rng);
  response::RepulsionPair p;
  p.cloth = {i, a, b, c};
  p.w = {1, -(1 - b1 - b2), -b1, -b2};
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (int k = 0; k < 4; ++k) r += p.w[k] * s.x.row(p.cloth[k]).transpose();
  const double alpha = 0.5 * kD / r.norm();
  Eigen::Vector3d q = r.unitOrthogonal();
  p.n = alpha * r.normalized() + std::sqrt(1 - alpha * alpha) * q;
  p.friction = 0.6;
  p.self = true;
  return p;
}

struct PairSetup {
  State s;
  ExternalForces ext;
};

PairSetup make_setup(std::mt19937_64& rng) {
  Material m;
  m.k0 = 500, m.k1 = 100, m.k2 = 400, m.k3 = 150, m.bending = 1e-2;
  PairSetup out{loom::test::sheet_state(5, 4, 1.0, 0.8, m), {}};
  State& s = out.s;
  loom::test::jiggle(s, rng, 0.05);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int i = 0; i < s.num_vertices(); ++i) s.v.row(i) = 0.2 * Eigen::RowVector3d(U(rng), U(rng), U(rng));
  ExternalForces& ext = out.ext;
  ext.gravity = Eigen::Vector3d(0, 0, -9.8);
  ext.repulsion_stiffness = kStiffness;
  ext.repulsion_thickness = kThickness;
  ext.friction_min_slip_speed = 1e-3;
  for (int i : {1, 7, 12}) ext.repulsion_pairs.push_back(obstacle_pair(s, i, Eigen::Vector3d(U(rng), U(rng), 1)));
  const int last = s.num_vertices() - 1;
  // vertex 0 against the far corner's face, and the far corner against a face at the start
  ext.repulsion_pairs.push_back(self_pair(s, 0, s.faces(s.num_faces() - 1, 0), s.faces(s.num_faces() - 1, 1),
                                          s.faces(s.num_faces() - 1, 2), rng));
  ext.repulsion_pairs.push_back(self_pair(s, last, s.faces(0, 0), s.faces(0, 1), s.faces(0, 2), rng));
  return out;
}

EnergyTerms only(bool repulsion, bool friction) {
  EnergyTerms t;
  t.stretching = t.bending = t.gravity = t.wind = t.handles = false;
  t.repulsion = repulsion;
  t.friction = friction;
  return t;
}

AssemblyResult run(const State& s, const ExternalForces& ext, const AssemblyOptions& opt, SystemMatrix* M) {
  AssemblyResult r;
  assemble(s, ext, opt, M, r);
  return r;
}

Eigen::VectorXd force_at(State s, const Eigen::VectorXd& x, const ExternalForces& ext, EnergyTerms t) {
  unflat(x, s.x);
  AssemblyOptions opt;
  opt.terms = t;
  return run(s, ext, opt, nullptr).force;
}
}  // namespace

TEST(RepulsionAssembly, ForceAndHessianMatchFiniteDifferences) {
  const auto seed = loom::test::test_seed(77);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  PairSetup su = make_setup(rng);
  const State& s = su.s;
  EnergyTerms all;  // everything conservative together with the repulsion
  all.wind = false, all.friction = false;
  AssemblyOptions opt;
  opt.terms = all;
  const AssemblyResult r = run(s, su.ext, opt, nullptr);
  ASSERT_EQ(r.active_repulsion_pairs, static_cast<int>(su.ext.repulsion_pairs.size()));
  ASSERT_GT(r.repulsion_energy, 0);
  // guard: the repulsion part of the force is not trivially zero
  opt.terms = only(true, false);
  const Eigen::VectorXd f_rep = run(s, su.ext, opt, nullptr).force;
  ASSERT_GT(f_rep.norm(), 1e-2);

  const Eigen::VectorXd x = flat(s.x);
  const double h = 1e-6;
  Eigen::VectorXd g_fd(x.size());
  for (int i = 0; i < x.size(); ++i) {
    State a = s, b = s;
    Eigen::VectorXd xa = x, xb = x;
    xa[i] += h, xb[i] -= h;
    unflat(xa, a.x), unflat(xb, b.x);
    AssemblyOptions o;
    o.terms = all;
    g_fd[i] = (run(a, su.ext, o, nullptr).potential_energy() - run(b, su.ext, o, nullptr).potential_energy()) / (2 * h);
  }
  EXPECT_LT(loom::test::rel_error(-r.force, g_fd), 1e-6);

  // Hessian of the repulsion alone: the exact one by finite differences of the force
  const EnergyTerms rep = only(true, false);
  Eigen::MatrixXd H_fd(x.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xa = x, xb = x;
    xa[i] += h, xb[i] -= h;
    H_fd.col(i) = -(force_at(s, xa, su.ext, rep) - force_at(s, xb, su.ext, rep)) / (2 * h);
  }
  ASSERT_GT(H_fd.norm(), 1.0);
  // exact product H v (what enters the right side)
  AssemblyOptions ohv;
  ohv.terms = rep;
  ohv.repulsion_hv_scale = 1.0;
  const Eigen::VectorXd hv = run(s, su.ext, ohv, nullptr).hv;
  EXPECT_LT(loom::test::rel_error(hv, H_fd * flat(s.v)), 1e-5);

  // assembled matrix: equal to the exact Hessian on the pattern-local (cloth-obstacle) pairs
  ExternalForces on_pattern = su.ext;
  on_pattern.repulsion_pairs.resize(3);
  Eigen::MatrixXd H_fd_on(x.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xa = x, xb = x;
    xa[i] += h, xb[i] -= h;
    H_fd_on.col(i) = -(force_at(s, xa, on_pattern, rep) - force_at(s, xb, on_pattern, rep)) / (2 * h);
  }
  SystemMatrix M;
  AssemblyOptions om;
  om.terms = rep;
  run(s, on_pattern, om, &M);
  EXPECT_LT(loom::test::rel_error(Eigen::MatrixXd(M.matrix()), H_fd_on), 1e-5);
  // with the self pairs the matrix exceeds the exact Hessian by a PSD correction
  run(s, su.ext, om, &M);
  const Eigen::MatrixXd A(M.matrix());
  const Eigen::MatrixXd diff = A - 0.5 * (H_fd + H_fd.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(diff);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-5 * A.norm());
  EXPECT_GT(diff.norm(), 1e-3 * A.norm());  // the off-pattern coupling was really treated
}

TEST(RepulsionAssembly, MatrixSymmetricPsdAndPatternKeptWithOffPatternSelfPairs) {
  const auto seed = loom::test::test_seed(78);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  PairSetup su = make_setup(rng);
  SystemMatrix M;
  AssemblyOptions opt;
  opt.terms = only(false, false);
  run(su.s, su.ext, opt, &M);
  const Eigen::Index nnz = M.matrix().nonZeros();
  for (bool friction : {false, true}) {
    opt.terms = only(true, friction);
    opt.repulsion_scale = 1.0;
    opt.friction_scale = friction ? 1.0 : 0.0;
    opt.friction_dt = friction ? 0.005 : 0.0;
    run(su.s, su.ext, opt, &M);
    EXPECT_EQ(M.matrix().nonZeros(), nnz);
    EXPECT_EQ(M.pattern_builds(), 1);
    const Eigen::MatrixXd A(M.matrix());
    ASSERT_GT(A.norm(), 1.0);
    EXPECT_LT((A - A.transpose()).norm(), 1e-12 * A.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9 * A.norm()) << "friction " << friction;
    // the self pairs' vertices are not coupled in the matrix (they stay off the pattern)
    const auto& p = su.ext.repulsion_pairs[3];
    EXPECT_EQ(A(3 * p.cloth[0], 3 * p.cloth[1]), 0.0);
  }
}

TEST(RepulsionAssembly, FrictionIsDampingOfTheTangentialSlip) {
  const auto seed = loom::test::test_seed(79);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  PairSetup su = make_setup(rng);
  ExternalForces ext = su.ext;
  ext.repulsion_pairs.resize(3);  // one cloth vertex each
  for (auto& p : ext.repulsion_pairs) p.fixed_velocity.setZero();
  AssemblyOptions opt;
  opt.terms = only(false, true);
  opt.friction_scale = 1.0;
  opt.friction_dt = 0.005;
  SystemMatrix M;
  const AssemblyResult r = run(su.s, ext, opt, &M);
  ASSERT_GT(r.force.norm(), 1e-4);  // not trivially zero
  const Eigen::VectorXd v = flat(su.s.v);
  // force = -C v with the matrix C
  EXPECT_LT(loom::test::rel_error(r.force, -(M.matrix() * v)), 1e-12);
  EXPECT_LT(r.force.dot(v), 0.0);  // dissipative
  for (const auto& p : ext.repulsion_pairs)  // no normal component
    EXPECT_NEAR(p.n.dot(r.force.segment<3>(3 * p.cloth[0])), 0.0, 1e-12);
  // friction off without a time step
  opt.friction_dt = 0;
  EXPECT_EQ(run(su.s, ext, opt, nullptr).force.norm(), 0.0);
}
