// Longer fuzz runs: 5 seeds x the 4 shipped meshes (>= 10,000 faces each), as `loom fuzz` runs them.
#include <gtest/gtest.h>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/remesh/fuzz.hpp"
#include "test_support.hpp"

using namespace loom;

TEST(FuzzSlow, FiveSeedsEveryShippedMesh) {
  const std::uint64_t base = test::test_seed(1);
  long performed = 0, attempted = 0;
  for (const auto& name : remesh::fuzz_mesh_names())
    for (std::uint64_t s = base; s < base + 5; ++s) {
      std::cout << "mesh " << name << " seed " << s << "\n";
      SCOPED_TRACE("mesh " + name + " seed " + std::to_string(s));
      core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh(name));
      remesh::FuzzOptions opt;
      opt.ops = 20000;
      opt.seed = s;
      remesh::FuzzResult r = remesh::run_fuzz(m, opt);
      ASSERT_TRUE(r.ok) << name << " seed " << s << " op " << r.op_index << " (" << r.op << ")\n"
                        << core::format_violations(r.violations);
      EXPECT_GE(r.faces_initial, 10000);
      EXPECT_EQ(r.after.euler_characteristic, r.before.euler_characteristic);
      EXPECT_EQ(r.after.boundary_loops, r.before.boundary_loops);
      EXPECT_EQ(r.after.components, r.before.components);
      EXPECT_NEAR(r.after.material_area, r.before.material_area, 1e-12 * r.before.material_area);
      EXPECT_GT(r.relocations, 0);
      performed += r.split.performed + r.flip.performed + r.collapse.performed + r.relocate.performed;
      attempted += r.attempted;
    }
  std::cout << performed << " of " << attempted << " operations performed\n";
  EXPECT_GE(performed, attempted / 2);
}
