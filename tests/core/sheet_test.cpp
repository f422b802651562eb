#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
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

// The triangle budget: 2 nx ny above max_faces is refused before anything is allocated (nx = ny
// = 100000 used to take 1.6 GB in 20 s), with the count, the limit and how to raise it.
TEST(Sheet, RefusesMoreTrianglesThanMaxFaces) {
  SheetSpec s;
  s.nx = s.ny = 100000;
  EXPECT_EQ(sheet_face_count(s), 2e10);
  try {
    make_sheet(s);
    ADD_FAILURE() << "a 100000 x 100000 sheet was made";
  } catch (const loom::Error& e) {
    const std::string what = e.what();
    for (const char* part : {"100000 x 100000 cells", "about 2e+10 triangles", "above the limit of 4000000",
                             "--max-faces", "remesh.max_faces"})
      EXPECT_NE(what.find(part), std::string::npos) << part << " missing from: " << what;
  }
  s.nx = 10;
  s.ny = 10;
  s.max_faces = 199;
  EXPECT_THROW(make_sheet(s), loom::Error);
  s.max_faces = 200;
  EXPECT_EQ(make_sheet(s).tris.size(), 200u);
  s.width = std::numeric_limits<double>::infinity();
  EXPECT_THROW(make_sheet(s), loom::Error);
}
