// The triangle budget of remeshing (remesh.max_faces): the up-front estimate against the count
// the remesher makes, the refusals of size fields that ask for far too many triangles or
// overflow, and the loop bounds of the remesher (each named in its RemeshError).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/face_estimate.hpp"
#include "loom/remesh/remesher.hpp"

using namespace loom;
using namespace loom::remesh;
using core::ClothMesh;

namespace {

ClothMesh sheet(int n, double width = 1, double height = 1, bool hole = false) {
  core::SheetSpec s;
  s.nx = s.ny = n;
  s.width = width;
  s.height = height;
  if (hole) s.holes.push_back({Eigen::Vector2d(0.3 * width, 0.3 * height), Eigen::Vector2d(0.6 * width, 0.6 * height)});
  return core::build_cloth_mesh(core::make_sheet(s));
}

// The RemeshError message of `run`, or "" when it does not throw one; `seconds` is how long it took.
template <class F>
std::string remesh_error(F&& run, double* seconds = nullptr) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string what;
  try {
    run();
  } catch (const RemeshError& e) {
    what = e.what();
  }
  if (seconds) *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return what;
}

void expect_contains(const std::string& text, const std::vector<std::string>& parts) {
  for (const auto& p : parts) EXPECT_NE(text.find(p), std::string::npos) << "'" << p << "' missing from: " << text;
}

struct Case {
  const char* name;
  const char* spec;
  int n;        // input sheet cells per side
  double side;  // sheet side, m
  bool hole;
};

}  // namespace

// remeshed_edge_length is measured here: the metric area per output triangle and the ratio
// actual / estimate of each case are printed; the ratio must stay within a factor 1.5 either way
// (measured: 0.82 to 1.22).
TEST(FaceEstimate, WithinAFactorOfTheRemeshedCount) {
  const Case cases[] = {
      {"uniform_0.05", "0.05", 2, 1, false},
      {"uniform_0.02_fine_input", "0.02", 10, 1, false},
      {"uniform_0.1_hole", "0.1", 10, 1, true},
      {"aniso_5to1_30deg", "0.1,0.02,30", 2, 1, false},
      {"aniso_10to1_0deg", "0.2,0.02,0", 2, 1, false},
      {"graded_0.02_0.1", "graded:0.02,0.1", 2, 1, false},
      {"graded_0.005_0.2_middle", "graded:0.005,0.2,0.3,0.7", 2, 1, false},
      {"coarsen_0.2_from_fine", "0.2", 30, 1, false},
      {"uniform_0.25_on_3m", "0.25", 1, 3, false},
  };
  for (const Case& c : cases) {
    ClothMesh m = sheet(c.n, c.side, c.side, c.hole);
    const MetricField metric = parse_size_spec(c.spec);
    const FaceEstimate e = estimate_faces(m, metric);
    const RemeshStats st = remesh_static(m, RemeshParams{}, metric);
    EXPECT_DOUBLE_EQ(st.estimated_faces, e.faces);
    const double ratio = static_cast<double>(m.num_faces()) / e.faces;
    std::cout << c.name << ": metric area " << e.metric_area << ", estimate " << e.faces << ", actual "
              << m.num_faces() << ", actual/estimate " << ratio << ", metric area per triangle "
              << e.metric_area / m.num_faces() << "\n";
    EXPECT_GT(ratio, 1 / 1.5) << c.name;
    EXPECT_LT(ratio, 1.5) << c.name;
  }
}

TEST(FaceEstimate, TheDynamicEstimateUsesTheFaceTensors) {
  ClothMesh m = sheet(4);
  for (core::FaceId f : m.mesh().faces()) m.face_sizing(f) = Tensor2::Identity() / (0.1 * 0.1);
  const FaceEstimate e = estimate_faces(m);
  EXPECT_NEAR(e.metric_area, 100, 1e-9);
  EXPECT_NEAR(e.faces, 100 / remeshed_triangle_metric_area, 1e-9);
}

TEST(FaceEstimate, QuadratureFollowsAStronglyGradedField) {
  // ∫ 1/h² over the unit square for h = h0 + (h1 - h0) x is (1/h0 - 1/h1) / (h1 - h0).
  ClothMesh m = sheet(1);
  const double h0 = 1e-3, h1 = 1;
  const FaceEstimate e = estimate_faces(m, graded_metric(h0, h1));
  const double exact = (1 / h0 - 1 / h1) / (h1 - h0);
  EXPECT_GT(e.metric_area, exact / 1.3);
  EXPECT_LT(e.metric_area, exact * 1.3);
}

TEST(FaceBudget, RefusesFieldsThatAskForFarTooManyTriangles) {
  for (const char* spec : {"1e-9", "1,1e-9,0", "graded:1e-9,1"}) {
    ClothMesh m = sheet(2);
    const std::size_t faces = m.num_faces();
    double s = 0;
    const std::string what = remesh_error([&] { remesh_static(m, RemeshParams{}, parse_size_spec(spec)); }, &s);
    expect_contains(what, {"remeshing would create about", "above the limit of 4000000", "--max-faces",
                           "remesh.max_faces", "metric area"});
    EXPECT_LT(s, 2.0) << spec;
    EXPECT_EQ(m.num_faces(), faces) << spec << ": refused before anything changed";
  }
}

TEST(FaceBudget, TheLimitIsAParameter) {
  ClothMesh m = sheet(2);
  RemeshParams p;
  p.max_faces = 100;  // uniform 0.05 makes about 1700
  expect_contains(remesh_error([&] { remesh_static(m, p, uniform_metric(0.05)); }),
                  {"above the limit of 100", "--max-faces"});
  p.max_faces = 10'000;
  EXPECT_EQ(remesh_error([&] { remesh_static(m, p, uniform_metric(0.05)); }), "");
}

TEST(FaceBudget, AWideSheetIsRefusedUpFront) {
  // The flat sheet 1e20 m wide at size 0.25 used to spin in flip_edges for minutes.
  for (double height : {1e20, 1.0}) {
    ClothMesh m = sheet(1, 1e20, height);
    double s = 0;
    const std::string what = remesh_error([&] { remesh_static(m, RemeshParams{}, uniform_metric(0.25)); }, &s);
    expect_contains(what, {"remeshing would create about", "triangles"});
    EXPECT_LT(s, 2.0);
  }
}

// A mesh whose material coordinates are scaled by `s` after it is built (the OBJ reader refuses
// coordinates that overflow the area; meshes made in code do not pass through it).
ClothMesh scaled_square(double s) {
  ClothMesh m = sheet(1);
  for (core::VertexId v : m.mesh().vertices()) m.u(v) = core::Point2(s * m.u(v).x(), s * m.u(v).y());
  return m;
}

TEST(FaceBudget, OverflowingMaterialCoordinatesAreAClearError) {
  ClothMesh m = scaled_square(1e300);
  double s = 0;
  const std::string what = remesh_error([&] { remesh_static(m, RemeshParams{}, uniform_metric(0.25)); }, &s);
  expect_contains(what, {"material area of face", "is not finite", "1e+300"});
  EXPECT_LT(s, 2.0);
  // 1e150: the area (1e300) is finite, the estimate (about 1e302 triangles) is refused.
  ClothMesh big = scaled_square(1e150);
  expect_contains(remesh_error([&] { remesh_static(big, RemeshParams{}, uniform_metric(0.25)); }),
                  {"remeshing would create about"});
  // ... and at 1e154 the metric area at size 1e-5 overflows.
  ClothMesh huge = scaled_square(1e154);
  expect_contains(remesh_error([&] { remesh_static(huge, RemeshParams{}, uniform_metric(1e-5)); }),
                  {"metric area", "overflows"});
}

TEST(FaceBudget, DynamicRemeshingIsRefusedBeforeSplitting) {
  ClothMesh m = sheet(2);
  RemeshParams p;
  p.sizing.size_max = 1e-4;  // every face asks for at least 1/size_max² = 1e8 m^-2
  p.sizing.size_min = 1e-5;
  const std::size_t faces = m.num_faces();
  double s = 0;
  expect_contains(remesh_error([&] { remesh::remesh(m, p); }, &s), {"remeshing would create about", "remesh.max_faces"});
  EXPECT_EQ(m.num_faces(), faces);
  EXPECT_LT(s, 2.0);
}

TEST(RemeshLoopBounds, EachLoopStopsAtItsBoundAndSaysSo) {
  {
    ClothMesh m = sheet(1);
    RemeshParams p;
    p.split_rounds_max = 1;  // a two-triangle sheet needs several rounds to reach 0.05
    expect_contains(remesh_error([&] { remesh_static(m, p, uniform_metric(0.05)); }),
                    {"split loop did not finish", "after 1 split rounds", "remesh.split_rounds_max"});
  }
  {
    // The flip and collapse loops stop at their bounds with a valid mesh and count the hit.
    ClothMesh m = sheet(6);
    const core::InvariantReference ref = core::make_reference(m);
    RemeshParams p;
    p.flip_round_factor = 1e-9;  // one round: the anisotropic field wants more
    RemeshStats st;
    EXPECT_EQ(remesh_error([&] { st = remesh_static(m, p, parse_size_spec("0.5,0.05,60")); }), "");
    EXPECT_GT(st.flip_caps, 0);
    EXPECT_TRUE(st.hit_bounds());
    EXPECT_TRUE(core::check_invariants(m, &ref).ok());
  }
  {
    ClothMesh m = sheet(40);
    const core::InvariantReference ref = core::make_reference(m);
    RemeshParams p;
    p.collapse_rounds_max = 1;  // coarsening 40 x 40 cells to 0.5 takes two passes
    RemeshStats st;
    EXPECT_EQ(remesh_error([&] { st = remesh_static(m, p, uniform_metric(0.5)); }), "");
    EXPECT_GT(st.collapses_left, 0);
    EXPECT_FALSE(st.collapse_converged);
    EXPECT_TRUE(core::check_invariants(m, &ref).ok());
  }
  {
    // The defaults leave every loop well inside its bound.
    ClothMesh m = sheet(40);
    RemeshStats st;
    EXPECT_EQ(remesh_error([&] { st = remesh_static(m, RemeshParams{}, uniform_metric(0.5)); }), "");
    EXPECT_FALSE(st.hit_bounds());
  }
}

TEST(FaceBudget, TheSplitLoopStopsWhenTheMeshGrowsPastTheLimit) {
  // This graded field's estimate (about 72000) is below the limit and its count (about 81000)
  // above it: the up-front check lets it start, the split loop stops it.
  ClothMesh m = sheet(2);
  const MetricField metric = parse_size_spec("graded:0.005,0.2,0.3,0.7");
  RemeshParams p;
  p.max_faces = 75'000;
  ASSERT_LT(estimate_faces(m, metric).faces, p.max_faces);
  expect_contains(remesh_error([&] { remesh_static(m, p, metric); }),
                  {"split loop: the mesh grew to", "past the limit of 75000", "the estimate was", "remesh.max_faces"});
}
