// One-sided obstacles: outward normals of faces, edges and vertices; the orientation check that
// refuses inward-facing or inconsistently oriented obstacles; and the predictive,
// one-pair-per-primitive cloth-obstacle proximity, checked against a brute-force nearest search.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <random>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/core/primitives.hpp"
#include "loom/physics/collision/obstacle_proximity.hpp"
#include "loom/physics/collision/obstacle_surface.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;
using loom::core::MatX3;
using loom::core::MatX3i;

namespace {
struct Body {
  MatX3 x;
  MatX3i faces;
};
Body from_soup(const loom::core::TriangleSoup& s, const Vector3d& offset = Vector3d::Zero()) {
  Body b;
  b.x.resize(static_cast<int>(s.x.size()), 3);
  for (int i = 0; i < b.x.rows(); ++i) b.x.row(i) = (s.x[i] + offset).transpose();
  b.faces.resize(static_cast<int>(s.tris.size()), 3);
  for (int f = 0; f < b.faces.rows(); ++f) b.faces.row(f) << s.tris[f][0], s.tris[f][1], s.tris[f][2];
  return b;
}
Vector3d row(const MatX3& x, int i) { return x.row(i).transpose(); }
}  // namespace

TEST(ObstacleSurface, NormalsOfAClosedBodyPointOutward) {
  const Body box = from_soup(loom::core::make_box(Vector3d(1, 2, 3)), Vector3d(5, 0, 0));
  col::ObstacleSurface s(box.faces, static_cast<int>(box.x.rows()));
  s.update(box.x);
  const Vector3d centre(5, 0, 0);
  for (int f = 0; f < box.faces.rows(); ++f) {
    const Vector3d c = (row(box.x, box.faces(f, 0)) + row(box.x, box.faces(f, 1)) + row(box.x, box.faces(f, 2))) / 3;
    EXPECT_NEAR(s.face_normal(f).norm(), 1, 1e-12);
    EXPECT_GT(s.face_normal(f).dot(c - centre), 0) << "face " << f;
    // each face normal of a box is an axis
    EXPECT_NEAR(s.face_normal(f).cwiseAbs().maxCoeff(), 1, 1e-12);
  }
  for (int v = 0; v < box.x.rows(); ++v) {
    // a box corner's normal is the mean of its three faces: (±1, ±1, ±1)/√3
    EXPECT_NEAR(s.vertex_normal(v).dot(row(box.x, v) - centre), (row(box.x, v) - centre).cwiseAbs().sum() / std::sqrt(3.0), 1e-9);
  }
  // an edge between two perpendicular faces: the normalised mean of both
  const int a = box.faces(0, 0), b = box.faces(0, 1);
  const Vector3d e = s.edge_normal(a, b);
  EXPECT_NEAR(e.norm(), 1, 1e-12);
  EXPECT_EQ(s.edge_normal(a, b), s.edge_normal(b, a));
  EXPECT_GT(e.dot(0.5 * (row(box.x, a) + row(box.x, b)) - centre), 0);
  EXPECT_EQ(s.edge_normal(0, 0), Vector3d::Zero()) << "not an edge";
  // normals follow the body: rotated positions give rotated normals
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  MatX3 rx = box.x;
  for (int i = 0; i < rx.rows(); ++i) rx.row(i) = (R * row(box.x, i)).transpose();
  col::ObstacleSurface r(box.faces, static_cast<int>(box.x.rows()));
  r.update(rx);
  for (int f = 0; f < box.faces.rows(); ++f) EXPECT_LT((r.face_normal(f) - R * s.face_normal(f)).norm(), 1e-12);
}

TEST(ObstacleSurface, BadTopologyAndPositionsAreErrors) {
  MatX3i faces(1, 3);
  faces << 0, 1, 5;
  EXPECT_THROW(col::ObstacleSurface(faces, 3), loom::Error);
  faces << 0, 1, 1;
  EXPECT_THROW(col::ObstacleSurface(faces, 3), loom::Error);
  faces << 0, 1, 2;
  col::ObstacleSurface s(faces, 3);
  MatX3 x = MatX3::Zero(3, 3);
  x(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(s.update(x), loom::Error);
  EXPECT_THROW(s.update(MatX3::Zero(4, 3)), loom::Error);
}

TEST(ObstacleOrientation, InwardOrInconsistentObstaclesAreNamed) {
  Body sphere = from_soup(loom::core::make_sphere(0.5, 8, 12));
  EXPECT_EQ(col::obstacle_orientation_problem(sphere.x, sphere.faces), "");
  Body inward = sphere;
  for (int f = 0; f < inward.faces.rows(); ++f) std::swap(inward.faces(f, 1), inward.faces(f, 2));
  const std::string in = col::obstacle_orientation_problem(inward.x, inward.faces);
  EXPECT_NE(in.find("point inward"), std::string::npos) << in;
  Body mixed = sphere;
  std::swap(mixed.faces(7, 1), mixed.faces(7, 2));
  const std::string mix = col::obstacle_orientation_problem(mixed.x, mixed.faces);
  EXPECT_NE(mix.find("not consistently oriented"), std::string::npos) << mix;
  // an open mesh (a ground quad) is fine either way up: its normals say where outside is
  MatX3 quad(4, 3);
  quad << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  MatX3i two(2, 3);
  two << 0, 1, 2, 0, 2, 3;
  EXPECT_EQ(col::obstacle_orientation_problem(quad, two), "");
}

TEST(ObstacleProximity, OnePairPerClothPrimitiveWithTheNearestObstaclePoint) {
  const auto seed = loom::test::test_seed(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  const Body sphere = from_soup(loom::core::make_sphere(0.3, 24, 48));
  col::ObstacleSurface surface(sphere.faces, static_cast<int>(sphere.x.rows()));
  surface.update(sphere.x);
  // A 0.4 m sheet draped as a cap 2-8 mm above the sphere (and a few vertices 1 mm inside).
  const int n = 20;
  Eigen::MatrixXd x((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const Vector3d flat(-0.2 + 0.4 * i / n, -0.2 + 0.4 * j / n, 0);
      const double h = (i * 7 + j * 3) % 11 == 0 ? -0.001 : 0.005 + 0.003 * U(rng);
      x.row(j * (n + 1) + i) = ((0.3 + h) * Vector3d(flat.x(), flat.y(), 0.3).normalized()).transpose();
    }
  col::SweptMesh cloth(loom::test::grid_faces(n, n), static_cast<int>(x.rows()));
  col::SweptMesh body(Eigen::MatrixXi(sphere.faces), static_cast<int>(sphere.x.rows()));
  const double reach = 0.01;
  const col::ProximityBetween p = col::obstacle_proximity(cloth, x, body, surface, Eigen::MatrixXd(sphere.x), reach);
  // one pair per cloth vertex, with the nearest point of the whole obstacle (brute force)
  std::vector<int> seen(x.rows(), 0);
  for (const auto& q : p.a_vertex_b_face) {
    ASSERT_EQ(seen[q.first]++, 0) << "vertex " << q.first << " has two pairs";
    double best = std::numeric_limits<double>::infinity();
    for (int f = 0; f < sphere.faces.rows(); ++f)
      best = std::min(best, col::vertex_face_proximity(x.row(q.first).transpose(), row(sphere.x, sphere.faces(f, 0)),
                                                       row(sphere.x, sphere.faces(f, 1)), row(sphere.x, sphere.faces(f, 2)))
                                .distance);
    EXPECT_NEAR(q.distance, best, 1e-12) << "vertex " << q.first;
    // outward normal: separation n · Σ w x is the signed height, negative for the vertices inside
    const Vector3d xv = x.row(q.first).transpose();
    Vector3d sep = xv;
    for (int k = 1; k < 4; ++k) sep += q.weights[k] * row(sphere.x, q.vertices[k]);
    EXPECT_GT(q.normal.dot(xv.normalized()), 0.95) << "normal points outward";
    EXPECT_NEAR(q.normal.dot(sep), xv.norm() - 0.3, 2e-3) << "signed height above the (faceted) sphere";
  }
  int inside = 0;
  for (int v = 0; v < x.rows(); ++v) {
    EXPECT_EQ(seen[v], 1) << "every vertex within reach has its pair: " << v;
    inside += x.row(v).norm() < 0.3;
  }
  EXPECT_GT(inside, 5);
  // cloth faces and edges: at most one pair each, all with outward normals
  std::vector<int> per_face(cloth.faces().rows(), 0), per_edge(cloth.edges().size(), 0);
  for (const auto& q : p.b_vertex_a_face) {
    EXPECT_EQ(per_face[q.second]++, 0);
    EXPECT_LT(q.normal.dot(row(sphere.x, q.first).normalized()), -0.95) << "from the cloth to the obstacle";
  }
  for (const auto& q : p.edge_edge) {
    EXPECT_EQ(per_edge[q.first]++, 0);
    EXPECT_TRUE(q.interior);
    EXPECT_GT(q.normal.dot(row(sphere.x, q.vertices[2]).normalized()), 0.95);
  }
  EXPECT_GT(p.b_vertex_a_face.size(), 10u);
  EXPECT_GT(p.edge_edge.size(), 10u);
}

TEST(ObstacleProximity, ReachCoversTheObstaclesMotionOverTheStep) {
  // A flat sheet 15 mm above a ground plane that rises 12 mm during the step: with the
  // proximity distance alone (10 mm) it is not seen; with the displacement added it is, with
  // the separation at the plane's end position (3 mm).
  MatX3 ground(4, 3);
  ground << -1, -1, 0.012, 1, -1, 0.012, 1, 1, 0.012, -1, 1, 0.012;
  MatX3i two(2, 3);
  two << 0, 1, 2, 0, 2, 3;
  col::ObstacleSurface surface(two, 4);
  surface.update(ground);
  const int n = 4;
  Eigen::MatrixXd x((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) x.row(j * (n + 1) + i) << 0.1 * i, 0.1 * j, 0.015;
  col::SweptMesh cloth(loom::test::grid_faces(n, n), static_cast<int>(x.rows()));
  col::SweptMesh body(Eigen::MatrixXi(two), 4);
  const auto end = Eigen::MatrixXd(ground);
  EXPECT_EQ(col::obstacle_proximity(cloth, x, body, surface, end, 0.002).a_vertex_b_face.size(), 0u);
  const auto p = col::obstacle_proximity(cloth, x, body, surface, end, 0.01 + 0.012);
  ASSERT_EQ(p.a_vertex_b_face.size(), x.rows());
  for (const auto& q : p.a_vertex_b_face) {
    EXPECT_NEAR(q.distance, 0.003, 1e-12);
    EXPECT_NEAR(q.normal.z(), 1, 1e-12);
  }
  EXPECT_THROW(col::obstacle_proximity(cloth, x, body, surface, end, 0.0), loom::Error);
}
