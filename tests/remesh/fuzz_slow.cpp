// Longer fuzz runs: 5 seeds x 3 meshes (sheet, sheet with holes, two components).
#include <gtest/gtest.h>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/remesh/fuzz.hpp"
#include "test_support.hpp"

using namespace loom;

TEST(FuzzSlow, FiveSeedsThreeMeshes) {
  const std::uint64_t base = test::test_seed(1);
  for (const char* name : {"sheet", "holes", "two-components"})
    for (std::uint64_t s = base; s < base + 5; ++s) {
      std::cout << "mesh " << name << " seed " << s << "\n";
      core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh(name));
      remesh::FuzzOptions opt;
      opt.ops = 20000;
      opt.seed = s;
      remesh::FuzzResult r = remesh::run_fuzz(m, opt);
      ASSERT_TRUE(r.ok) << name << " seed " << s << " op " << r.op_index << " (" << r.op << ")\n"
                        << core::format_violations(r.violations);
      EXPECT_EQ(r.after.euler_characteristic, r.before.euler_characteristic);
      EXPECT_EQ(r.after.boundary_loops, r.before.boundary_loops);
      EXPECT_NEAR(r.after.material_area, r.before.material_area, 1e-12 * r.before.material_area);
    }
}
