// Randomized operation sequences under the invariant checker (short runs; fuzz_slow.cpp runs
// longer ones). Seeds are printed; LOOM_SEED overrides them.
#include <gtest/gtest.h>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/invariants.hpp"
#include "loom/remesh/fuzz.hpp"
#include "test_support.hpp"

using namespace loom;

TEST(Fuzz, EveryMeshStaysValid) {
  const std::uint64_t seed = test::test_seed(20261213);
  for (const auto& name : remesh::fuzz_mesh_names()) {
    std::cout << "mesh " << name << " seed " << seed << "\n";
    core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh(name));
    remesh::FuzzOptions opt;
    opt.ops = 3000;
    opt.seed = seed;
    remesh::FuzzResult r = remesh::run_fuzz(m, opt);
    ASSERT_TRUE(r.ok) << name << " seed " << seed << " op " << r.op_index << " (" << r.op << ")\n"
                      << core::format_violations(r.violations);
    // Guard: the run really changed the mesh with every kind of operation.
    EXPECT_GT(r.splits, 100) << name;
    EXPECT_GT(r.flips, 100) << name;
    EXPECT_GT(r.collapses, 100) << name;
    long tallied = 0;
    for (const auto& [why, n] : r.refused_by) tallied += n;
    EXPECT_EQ(tallied, r.refused);
    EXPECT_EQ(r.splits + r.flips + r.collapses + r.refused, opt.ops);
    EXPECT_EQ(r.after.euler_characteristic, r.before.euler_characteristic);
    EXPECT_EQ(r.after.boundary_loops, r.before.boundary_loops);
    EXPECT_EQ(r.after.components, r.before.components);
    EXPECT_NEAR(r.after.material_area, r.before.material_area, 1e-12 * r.before.material_area);
  }
}

TEST(Fuzz, SameSeedSameSequence) {
  const std::uint64_t seed = test::test_seed(5);
  std::cout << "seed " << seed << "\n";
  remesh::FuzzOptions opt;
  opt.ops = 500;
  opt.seed = seed;
  core::ClothMesh a = core::build_cloth_mesh(remesh::fuzz_mesh("hole"));
  core::ClothMesh b = core::build_cloth_mesh(remesh::fuzz_mesh("hole"));
  auto ra = remesh::run_fuzz(a, opt), rb = remesh::run_fuzz(b, opt);
  EXPECT_EQ(ra.splits, rb.splits);
  EXPECT_EQ(ra.collapses, rb.collapses);
  EXPECT_EQ(a.num_faces(), b.num_faces());
  opt.seed = seed + 1;
  core::ClothMesh c = core::build_cloth_mesh(remesh::fuzz_mesh("hole"));
  auto rc = remesh::run_fuzz(c, opt);
  EXPECT_TRUE(rc.splits != ra.splits || rc.collapses != ra.collapses || c.num_faces() != a.num_faces());
}

TEST(Fuzz, ReportsABrokenInitialMesh) {
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("sheet"));
  // Invert one material triangle behind the mesh's back: the fuzzer must report it.
  auto v = *m.mesh().vertices().begin();
  m.u(v) = core::Point2(5, 5);
  remesh::FuzzOptions opt;
  opt.ops = 10;
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.op, "initial mesh");
  EXPECT_FALSE(r.violations.empty());
}

TEST(Fuzz, UnknownMeshNameIsAClearError) {
  try {
    remesh::fuzz_mesh("torus");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown mesh 'torus'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two-components"), std::string::npos) << e.what();
  }
}
