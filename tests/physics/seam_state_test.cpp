// Physics on world nodes (issue 14): a cloth with seams is one set of rows per world point, its
// faces with their own panels' material coordinates and a bending hinge across every sewn edge.
// Two squares sewn along an edge are, to the physics, the same cloth as the one 2 x 1 sheet with
// the same triangles: the same rows, masses, rest data, energies and forces.
#include <gtest/gtest.h>

#include <random>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/export.hpp"
#include "loom/core/soup.hpp"
#include "loom/physics/assembly.hpp"
#include "loom/physics/state.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::physics;

namespace {

// The 2 x 1 rectangle [0, 2] x [0, 1] of four triangles; with `sewn`, its right square is a
// second panel at u + (5, 0) sewn to the left one along x = 1.
core::TriangleSoup rectangle(bool sewn) {
  core::TriangleSoup s;
  s.x = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  for (const auto& x : s.x) s.u.emplace_back(x.x(), x.y());
  s.tris = {{0, 1, 2}, {0, 2, 3}, {1, 4, 5}, {1, 5, 2}};
  if (!sewn) return s;
  // the right panel's own copies of the shared points 1 and 2 (rows 6, 7), shifted in u
  s.x.push_back(s.x[1]);
  s.x.push_back(s.x[2]);
  s.u.emplace_back(6, 0);
  s.u.emplace_back(6, 1);
  s.u[4] += Eigen::Vector2d(5, 0);
  s.u[5] += Eigen::Vector2d(5, 0);
  s.node = {0, 1, 2, 3, 4, 5, 1, 2};
  s.tris = {{0, 1, 2}, {0, 2, 3}, {6, 4, 5}, {6, 5, 7}};
  return s;
}

}  // namespace

TEST(SeamState, ExportGivesOneRowPerWorldNode) {
  const core::ClothMesh m = core::build_cloth_mesh(rectangle(true));
  ASSERT_TRUE(m.has_seams());
  const core::MeshArrays a = core::export_arrays(m);
  EXPECT_EQ(a.num_vertices(), 6) << "8 material vertices on 6 world points";
  EXPECT_EQ(a.face_u.rows(), 4);
  EXPECT_EQ(a.hinges.rows(), 3) << "two interior edges and the sewn one";
  for (core::VertexId v : m.mesh().vertices()) {
    const int row = a.index.to_dense[v.idx()];
    ASSERT_GE(row, 0);
    EXPECT_EQ(a.x(row, 0), m.x(v).x());
  }
  // the world boundary: every row lies on it here (a 2 x 1 rectangle), the sewn edge is not
  int boundary_rows = 0;
  for (auto b : a.boundary) boundary_rows += b;
  EXPECT_EQ(boundary_rows, 6);
  // moving a row moves every vertex of its node
  core::MeshArrays moved = a;
  moved.x.array() += 0.5;
  core::ClothMesh back = m;
  core::import_arrays(back, moved);
  for (core::VertexId v : back.mesh().vertices()) EXPECT_EQ(back.x(v).x(), m.x(v).x() + 0.5);
}

TEST(SeamState, TwoSewnSquaresAreTheSheetOfTheSameTriangles) {
  const std::uint64_t seed = test::test_seed(1412);
  std::cout << "seed " << seed << "\n";
  const core::MeshArrays plain = core::export_arrays(core::build_cloth_mesh(rectangle(false)));
  const core::MeshArrays sewn = core::export_arrays(core::build_cloth_mesh(rectangle(true)));
  ASSERT_EQ(plain.num_vertices(), sewn.num_vertices());
  // the rows of both are the world points in the same order (the right panel's copies share
  // the left panel's rows)
  EXPECT_TRUE(plain.x == sewn.x);
  Material mat;
  mat.bending = 1e-3;
  State a = build_state(plain, mat), b = build_state(sewn, mat);
  EXPECT_TRUE(a.mass.isApprox(b.mass, 1e-15));
  EXPECT_NEAR(a.rest_area.sum(), b.rest_area.sum(), 1e-15);
  ASSERT_EQ(a.num_hinges(), b.num_hinges());
  std::vector<double> wa(a.hinge_weight.data(), a.hinge_weight.data() + a.num_hinges()),
      wb(b.hinge_weight.data(), b.hinge_weight.data() + b.num_hinges());
  std::sort(wa.begin(), wa.end());
  std::sort(wb.begin(), wb.end());
  for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_NEAR(wa[i], wb[i], 1e-15);
  // the same random deformation: the same energies and forces
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-0.05, 0.05);
  for (int i = 0; i < a.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) a.x(i, k) += d(rng);
  b.x = a.x;
  AssemblyOptions opt;
  opt.terms = EnergyTerms{true, true, false, false, false};
  AssemblyResult ra, rb;
  assemble(a, {}, opt, nullptr, ra);
  assemble(b, {}, opt, nullptr, rb);
  EXPECT_GT(ra.bending_energy, 0);
  EXPECT_NEAR(ra.stretching_energy, rb.stretching_energy, 1e-12 * ra.stretching_energy);
  EXPECT_NEAR(ra.bending_energy, rb.bending_energy, 1e-12 * ra.bending_energy) << "the hinge across the seam bends";
  EXPECT_LT((ra.force - rb.force).norm(), 1e-10 * ra.force.norm());
}
