// The sizing field on meshes with analytic answers: cylinder curvature, uniform compression,
// linear velocity, obstacle proximity to a plane, area-weighted vertex tensors (METHOD.md §2).
#include <gtest/gtest.h>

#include <CGAL/boost/graph/iterator.h>

#include <cmath>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/sizing_field.hpp"

using namespace loom;
using namespace loom::remesh;
using core::ClothMesh;

namespace {

// A flat sheet whose world positions are f(u).
template <class Fn>
ClothMesh mapped_sheet(double width, double height, int nx, int ny, Fn f) {
  core::SheetSpec s;
  s.width = width;
  s.height = height;
  s.nx = nx;
  s.ny = ny;
  s.pattern = core::DiagonalPattern::Uniform;
  core::TriangleSoup soup = core::make_sheet(s);
  for (std::size_t i = 0; i < soup.u.size(); ++i) soup.x[i] = f(soup.u[i]);
  return core::build_cloth_mesh(soup);
}

bool touches_boundary(const ClothMesh& m, core::FaceId f) {
  for (auto v : m.face_vertices(f))
    if (m.mesh().is_border(v, true)) return true;
  return false;
}

Eigen::Vector2d u_of(const ClothMesh& m, core::VertexId v) { return {m.u(v).x(), m.u(v).y()}; }

}  // namespace

TEST(SizingField, CylinderCurvatureBothEstimates) {
  const double r = 0.5, dphi = 0.05;
  const int nx = 12, ny = 6;
  ClothMesh m = mapped_sheet(r * dphi * nx, 0.3, nx, ny, [&](const Eigen::Vector2d& u) {
    double phi = u.x() / r;
    return Eigen::Vector3d(r * std::sin(phi), u.y(), r * std::cos(phi));
  });
  SizingParams p;
  auto comps = face_sizing_components(m, p);
  const double expect = 1 / (r * r) / (p.refine_angle * p.refine_angle);  // (1/r)²/Δθ²
  int checked = 0;
  for (core::FaceId f : m.mesh().faces()) {
    if (touches_boundary(m, f)) continue;
    for (const Tensor2* M : {&comps[f.idx()].curvature_dihedral, &comps[f.idx()].curvature_normals}) {
      Eigen::Vector2d l = eigenvalues(*M);
      EXPECT_NEAR(l[1], expect, 1e-3 * expect) << "face " << f.idx();
      EXPECT_NEAR(l[0], 0, 1e-6 * expect) << "face " << f.idx();
      EXPECT_NEAR((*M)(0, 0), expect, 1e-3 * expect) << "across the axis (u_x)";
      EXPECT_NEAR((*M)(1, 1), 0, 1e-6 * expect) << "along the axis (u_y)";
    }
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(SizingField, UniformCompressionOnAMesh) {
  const double s = 0.9;
  ClothMesh m = mapped_sheet(1, 1, 4, 4, [&](const Eigen::Vector2d& u) { return Eigen::Vector3d(s * u.x(), s * u.y(), 0); });
  SizingParams p;
  auto comps = face_sizing_components(m, p);
  const double c = p.refine_compression, expect = (1 - s * s) / (c * c);
  for (core::FaceId f : m.mesh().faces()) {
    EXPECT_TRUE(comps[f.idx()].compression.isApprox(expect * Tensor2::Identity(), 1e-9)) << comps[f.idx()].compression;
    EXPECT_TRUE(comps[f.idx()].curvature_dihedral.isZero(1e-9));
  }
}

TEST(SizingField, LinearVelocityField) {
  ClothMesh m = mapped_sheet(1, 1, 3, 3, [](const Eigen::Vector2d& u) { return Eigen::Vector3d(u.x(), u.y(), 0); });
  Mat32 A;
  A << 0.3, -0.2, 0.1, 0.5, -0.4, 0.25;
  for (auto v : m.mesh().vertices()) {
    Eigen::Vector3d vel = A * u_of(m, v);
    m.velocity(v) = core::Vector3(vel.x(), vel.y(), vel.z());
  }
  SizingParams p;
  auto comps = face_sizing_components(m, p);
  Tensor2 expect = A.transpose() * A / (p.refine_velocity * p.refine_velocity);  // (∇v)ᵀ∇v/Δv²
  for (core::FaceId f : m.mesh().faces()) EXPECT_TRUE(comps[f.idx()].velocity.isApprox(expect, 1e-9));
}

TEST(SizingField, ObstaclePlaneProximity) {
  // Sheet tilted over the plane z = 0: h = a + b u_x at every node, ∇h = (b, 0).
  const double a = 0.01, b = 0.02;
  ClothMesh m = mapped_sheet(1, 1, 4, 4, [&](const Eigen::Vector2d& u) { return Eigen::Vector3d(u.x(), u.y(), a + b * u.x()); });
  PlaneObstacle plane(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1));
  SizingContext ctx;
  ctx.obstacles = {&plane};
  ctx.repulsion_thickness = 0.005;  // reach 10 × 5 mm = 5 cm: every node
  SizingParams p;
  auto comps = face_sizing_components(m, p, ctx);
  for (core::FaceId f : m.mesh().faces()) {
    double sum = 0;
    for (auto v : m.face_vertices(f)) {
      double h = a + b * m.u(v).x();
      sum += b * b / (h * h);
    }
    Tensor2 expect = Tensor2::Zero();
    expect(0, 0) = sum / 3;  // (1/3) Σ_v ∇hᵀ∇h / h_v²
    EXPECT_TRUE(comps[f.idx()].obstacle.isApprox(expect, 1e-9)) << comps[f.idx()].obstacle;
  }
  // Out of reach: nothing; switched off: nothing.
  ctx.repulsion_thickness = 1e-4;
  for (const auto& c : face_sizing_components(m, p, ctx)) EXPECT_TRUE(c.obstacle.isZero());
  ctx.repulsion_thickness = 0.005;
  p.criteria.obstacle = false;
  for (const auto& c : face_sizing_components(m, p, ctx)) EXPECT_TRUE(c.obstacle.isZero());
}

TEST(SizingField, SphereObstacleNearestPoint) {
  SphereObstacle s(Eigen::Vector3d(0, 0, 0), 1.0);
  auto q = s.nearest_point(Eigen::Vector3d(0, 0, 1.02), 0.05);
  ASSERT_TRUE(q.has_value());
  EXPECT_TRUE(q->isApprox(Eigen::Vector3d(0, 0, 1)));
  EXPECT_FALSE(s.nearest_point(Eigen::Vector3d(0, 0, 1.2), 0.05).has_value());
}

TEST(SizingField, VertexTensorsAreAreaWeightedMeans) {
  ClothMesh m = mapped_sheet(1, 1, 2, 2, [](const Eigen::Vector2d& u) { return Eigen::Vector3d(u.x(), u.y(), 0); });
  int k = 0;
  for (core::FaceId f : m.mesh().faces()) m.face_sizing(f) = Tensor2::Identity() * (++k);
  compute_vertex_sizing(m);
  for (core::VertexId v : m.mesh().vertices()) {
    Tensor2 sum = Tensor2::Zero();
    double area = 0;
    for (core::FaceId f : CGAL::faces_around_target(m.mesh().halfedge(v), m.mesh())) {
      if (f == core::Mesh::null_face()) continue;
      sum += m.material_area(f) * m.face_sizing(f);
      area += m.material_area(f);
    }
    EXPECT_TRUE(m.sizing(v).isApprox(sum / area, 1e-12));
  }
  // compute_sizing clamps: a flat sheet at rest gets 1/size_max² everywhere.
  SizingParams p;
  compute_sizing(m, p);
  for (core::VertexId v : m.mesh().vertices())
    EXPECT_TRUE(m.sizing(v).isApprox(Tensor2::Identity() / (p.size_max * p.size_max), 1e-9));
}
