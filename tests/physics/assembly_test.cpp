// Assembly of all energies (METHOD.md §4): assembled gradient and Hessian against finite
// differences, internal forces summing to zero, the sparsity pattern reused across steps.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cstdio>
#include <cstring>
#include <random>

#include "fd_support.hpp"
#include "loom/core/errors.hpp"
#include "loom/physics/assembly.hpp"
#include "loom/physics/energies/bending.hpp"
#include "loom/physics/energies/stretching.hpp"
#include "loom/physics/vertex_corners.hpp"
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

// Assembly adds the element terms in parallel over vertices (each vertex takes the corners at it
// in element order). This checks the promise that makes it reproducible: the matrix, the force and
// H v are bit for bit the sums of one serial loop over the faces and then the hinges, in element
// order. The sheet has more faces than one assembly batch (16,384), so the per-vertex cursors
// carry over from one batch to the next.
namespace {
// The matrix, force and H v of assemble() against one serial loop over the faces and then the
// hinges, in element order: bit for bit.
void expect_serial_sums(const State& s, const AssemblyOptions& opt) {
  SystemMatrix M;
  AssemblyResult r;
  assemble(s, {}, opt, &M, r);
  Eigen::SparseMatrix<double> A = M.matrix();
  std::fill(A.valuePtr(), A.valuePtr() + A.nonZeros(), 0.0);
  Eigen::VectorXd force = Eigen::VectorXd::Zero(3 * s.num_vertices()), hv = force;
  auto add = [&](const int* t, int k, const auto& g, const auto& H) {
    for (int a = 0; a < k; ++a) force.segment<3>(3 * t[a]) -= g.template segment<3>(3 * a);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) {
        const Eigen::Matrix3d B = H.template block<3, 3>(3 * a, 3 * b);
        for (int c = 0; c < 3; ++c)
          for (int q = 0; q < 3; ++q) A.coeffRef(3 * t[a] + q, 3 * t[b] + c) += opt.elastic_scale * B(q, c);
        hv.segment<3>(3 * t[a]) += opt.elastic_hv_scale * B * s.v.row(t[b]).transpose();
      }
  };
  const Material& m = s.material;
  const stretching::Stiffness k{m.k0, m.k1, m.k2, m.k3};
  if (opt.terms.stretching)
    for (int f = 0; f < s.num_faces(); ++f) {
      const int t[3] = {s.faces(f, 0), s.faces(f, 1), s.faces(f, 2)};
      stretching::Vec9 x;
      for (int a = 0; a < 3; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
      Eigen::Matrix2d beta;
      beta << s.Dm_inv(f, 0), s.Dm_inv(f, 1), s.Dm_inv(f, 2), s.Dm_inv(f, 3);
      add(t, 3, stretching::gradient(x, beta, s.rest_area[f], k), stretching::hessian(x, beta, s.rest_area[f], k, true));
    }
  if (opt.terms.bending)
    for (int h = 0; h < s.num_hinges(); ++h) {
      const int t[4] = {s.hinges(h, 0), s.hinges(h, 1), s.hinges(h, 2), s.hinges(h, 3)};
      bending::Vec12 x;
      for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
      const double rest = s.hinge_rest_angle[h], w = s.hinge_weight[h];
      add(t, 4, bending::gradient(x, rest, w, m.bending), bending::hessian(x, rest, w, m.bending));
    }
  ASSERT_EQ(A.nonZeros(), M.matrix().nonZeros());
  ASSERT_GT(A.norm(), 1.0);
  auto same = [](const double* a, const double* b, Eigen::Index n) {
    return std::memcmp(a, b, static_cast<std::size_t>(n) * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(A.valuePtr(), M.matrix().valuePtr(), A.nonZeros())) << "matrix";
  EXPECT_TRUE(same(force.data(), r.force.data(), force.size())) << "force";
  EXPECT_TRUE(same(hv.data(), r.hv.data(), hv.size())) << "H v";
  // without a matrix (energies and forces only), the same force
  AssemblyResult no_matrix;
  assemble(s, {}, opt, nullptr, no_matrix);
  EXPECT_TRUE(same(force.data(), no_matrix.force.data(), force.size())) << "force without a matrix";
}
}  // namespace

// Assembly adds the element terms in parallel over vertices (each vertex takes the corners at it
// in element order). This checks the promise that makes it reproducible: the sums are bit for bit
// those of one serial loop over the elements. The sheet has more faces than one assembly batch
// (16,384), so the per-vertex cursors carry over from one batch to the next; and faces that name a
// vertex twice (as a sewn seam can) get their additions in the serial loop's order too.
TEST(Assembly, ElementTermsAreSummedInElementOrderBitForBit) {
  const auto seed = loom::test::test_seed(11);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  State s = loom::test::sheet_state(92, 92, 1.0, 1.0, test_material());
  ASSERT_GT(s.num_faces(), 16384);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int i = 0; i < s.num_vertices(); ++i) {
    s.x(i, 2) += 0.02 * std::sin(7 * s.x(i, 0)) + 0.002 * d(rng);
    for (int c = 0; c < 3; ++c) s.v(i, c) = d(rng);
  }
  AssemblyOptions opt;
  opt.terms.gravity = opt.terms.wind = opt.terms.handles = false;
  opt.elastic_scale = 0.7, opt.elastic_hv_scale = 0.5;
  expect_serial_sums(s, opt);
  // faces with a repeated corner (rest data kept from the sheet; bending off: the hinges at
  // such a face have no normal)
  std::uniform_int_distribution<int> pick(0, s.num_faces() - 1);
  for (int k = 0; k < 20; ++k) {
    const int f = pick(rng);
    s.faces(f, k % 3) = s.faces(f, (k + 1) % 3);
  }
  opt.terms.bending = false;
  expect_serial_sums(s, opt);
}

// The per-vertex corner lists: every corner once, grouped by vertex, in element order; an
// index out of range is an error that names the element.
TEST(VertexCorners, ListsEachVertexsCornersInElementOrder) {
  MatX3i faces(3, 3);
  faces << 0, 1, 2, 2, 1, 3, 3, 4, 2;
  const VertexCorners c(faces, 6);
  ASSERT_EQ(c.vertices(), 6);
  EXPECT_EQ(c.corners_per_element(), 3);
  std::vector<std::vector<std::pair<int, int>>> got(6);
  for (int v = 0; v < 6; ++v)
    for (int i = c.begin(v); i < c.end(v); ++i) got[v].push_back({c.element(i), c.corner(i)});
  using P = std::vector<std::pair<int, int>>;
  EXPECT_EQ(got[0], (P{{0, 0}}));
  EXPECT_EQ(got[1], (P{{0, 1}, {1, 1}}));
  EXPECT_EQ(got[2], (P{{0, 2}, {1, 0}, {2, 2}}));
  EXPECT_EQ(got[3], (P{{1, 2}, {2, 0}}));
  EXPECT_EQ(got[4], (P{{2, 1}}));
  EXPECT_TRUE(got[5].empty());
  faces(2, 1) = 6;
  try {
    VertexCorners bad(faces, 6);
    ADD_FAILURE() << "no error";
  } catch (const loom::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("element 2 names vertex 6 of 6"), std::string::npos) << e.what();
  }
}
