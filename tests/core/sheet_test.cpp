#include <gtest/gtest.h>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/sheet.hpp"

using namespace loom::core;

TEST(Sheet, CountsAreaAndTopology) {
  for (auto pattern : {DiagonalPattern::Uniform, DiagonalPattern::Alternating}) {
    SheetSpec s;
    s.width = 2.0;
    s.height = 0.5;
    s.nx = 7;
    s.ny = 3;
    s.pattern = pattern;
    ClothMesh m = build_cloth_mesh(make_sheet(s));
    EXPECT_EQ(m.num_vertices(), 8u * 4u);
    EXPECT_EQ(m.num_faces(), 2u * 7u * 3u);
    InvariantReport r = check_invariants(m);
    EXPECT_TRUE(r.ok()) << format_violations(r.violations);
    EXPECT_EQ(r.euler_characteristic, 1);
    EXPECT_EQ(r.boundary_loops, 1);
    EXPECT_NEAR(r.material_area, 1.0, 1e-12);
  }
}
