// The flat-array state (METHOD.md §1): lumped masses, rest data, hinges, bad input.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "loom/core/errors.hpp"
#include "sheet_support.hpp"

using namespace loom::physics;

TEST(State, LumpedMassesSumToDensityTimesArea) {
  Material mat;
  mat.density = 0.2;
  for (auto [nx, ny, w, h] : {std::tuple{1, 1, 1.0, 1.0}, {4, 3, 2.0, 0.5}, {7, 9, 0.3, 1.1}}) {
    State s = loom::test::sheet_state(nx, ny, w, h, mat);
    EXPECT_NEAR(s.mass.sum(), mat.density * w * h, 1e-12);
    EXPECT_NEAR(s.rest_area.sum(), w * h, 1e-12);
    EXPECT_EQ(s.num_faces(), 2 * nx * ny);
    // interior edges of an nx x ny grid: horizontal + vertical + diagonals
    EXPECT_EQ(s.num_hinges(), nx * (ny - 1) + ny * (nx - 1) + nx * ny);
    for (int i = 0; i < s.num_vertices(); ++i) EXPECT_GT(s.mass[i], 0.0);
    for (int h2 = 0; h2 < s.num_hinges(); ++h2) {
      EXPECT_EQ(s.hinge_rest_angle[h2], 0.0);
      EXPECT_GT(s.hinge_weight[h2], 0.0);
    }
  }
}

TEST(State, InverseRestMatricesReproduceIdentityAtRest) {
  State s = loom::test::sheet_state(3, 2, 1.5, 1.0);
  for (int f = 0; f < s.num_faces(); ++f) {
    Eigen::Matrix2d beta;
    beta << s.Dm_inv(f, 0), s.Dm_inv(f, 1), s.Dm_inv(f, 2), s.Dm_inv(f, 3);
    Eigen::Matrix2d Dm;
    Dm.col(0) = (s.u.row(s.faces(f, 1)) - s.u.row(s.faces(f, 0))).transpose();
    Dm.col(1) = (s.u.row(s.faces(f, 2)) - s.u.row(s.faces(f, 0))).transpose();
    EXPECT_LT((Dm * beta - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(s.rest_area[f], 0.5 * Dm.determinant(), 1e-15);
  }
}

TEST(State, RebuildBumpsTopologyVersion) {
  State s = loom::test::sheet_state(2, 2);
  const long v = s.topology_version;
  rebuild_rest_data(s);
  EXPECT_EQ(s.topology_version, v + 1);
}

TEST(State, InvertedMaterialTriangleIsAClearError) {
  loom::core::SheetSpec spec;
  spec.nx = spec.ny = 2;
  auto arrays = arrays_from_soup(loom::core::make_sheet(spec));
  std::swap(arrays.faces(3, 1), arrays.faces(3, 2));  // clockwise in u
  try {
    build_state(arrays, Material{});
    FAIL() << "expected MeshError";
  } catch (const loom::MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("face 3"), std::string::npos) << e.what();
  }
}

TEST(State, NonFiniteInputNamesTheVertex) {
  loom::core::SheetSpec spec;
  spec.nx = spec.ny = 2;
  auto arrays = arrays_from_soup(loom::core::make_sheet(spec));
  arrays.v(4, 1) = std::nan("");
  try {
    build_state(arrays, Material{});
    FAIL() << "expected MeshError";
  } catch (const loom::MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("velocity of vertex 4"), std::string::npos) << e.what();
  }
}
