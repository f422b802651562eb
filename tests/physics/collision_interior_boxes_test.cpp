// SweptMesh::update_interior_proximity: the tighter boxes for interior proximity pairs lose no
// pair (against brute force over all pairs, on smooth sheets and on adversarial soups: nearly
// parallel edges, needle faces, points on the prism's rim, far from the origin), and they cull
// the in-plane neighbours a fine sheet is full of.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;

namespace {

using loom::test::grid_faces;
using Pairs = std::vector<std::array<int, 2>>;

Vector3d at(const Eigen::MatrixXd& x, int i) { return x.row(i).transpose(); }

bool kept(const col::ProximityPair& p, double distance) { return p.distance < distance && p.interior; }

// Brute force: every non-adjacent pair whose closest points are interior and closer than d.
void brute_force_self(const col::SweptMesh& m, const Eigen::MatrixXd& x, double d, Pairs& vf, Pairs& ee) {
  const auto& F = m.faces();
  for (int v = 0; v < x.rows(); ++v)
    for (int f = 0; f < F.rows(); ++f) {
      if (F(f, 0) == v || F(f, 1) == v || F(f, 2) == v) continue;
      if (kept(col::vertex_face_proximity(at(x, v), at(x, F(f, 0)), at(x, F(f, 1)), at(x, F(f, 2))), d)) vf.push_back({v, f});
    }
  const auto& E = m.edges();
  for (std::size_t e = 0; e < E.size(); ++e)
    for (std::size_t g = e + 1; g < E.size(); ++g) {
      if (E[e][0] == E[g][0] || E[e][0] == E[g][1] || E[e][1] == E[g][0] || E[e][1] == E[g][1]) continue;
      if (kept(col::edge_edge_proximity(at(x, E[e][0]), at(x, E[e][1]), at(x, E[g][0]), at(x, E[g][1])), d))
        ee.push_back({int(e), int(g)});
    }
}

Pairs keys(const std::vector<col::ProximityPair>& pairs, col::ProximityPair::Kind kind) {
  Pairs k;
  for (const auto& p : pairs)
    if (p.kind == kind) k.push_back({p.first, p.second});
  return k;
}

// A soup of triangles (three vertices each) built to sit on the edges of the boxes' bounds.
struct Soup {
  std::vector<Vector3d> points;
  void triangle(const Vector3d& a, const Vector3d& b, const Vector3d& c) { points.insert(points.end(), {a, b, c}); }
  Eigen::MatrixXi faces() const {
    Eigen::MatrixXi f(points.size() / 3, 3);
    for (int i = 0; i < f.rows(); ++i) f.row(i) << 3 * i, 3 * i + 1, 3 * i + 2;
    return f;
  }
  Eigen::MatrixXd x() const {
    Eigen::MatrixXd m(points.size(), 3);
    for (std::size_t i = 0; i < points.size(); ++i) m.row(i) = points[i].transpose();
    return m;
  }
};

Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Vector3d u;
  do u = Vector3d(n(rng), n(rng), n(rng));
  while (u.norm() < 1e-3);
  return u.normalized();
}

// Adversarial pieces at scale `d` around offset `origin`: pairs of nearly parallel edges joined
// by a nearly perpendicular vector of length just under or over d; needle faces; points just
// inside and outside a face's prism near its rim. Directions are random, and some pieces are
// axis-aligned, where the edge boxes are thinnest.
Soup adversarial_soup(std::mt19937_64& rng, double d, const Vector3d& origin, int pieces) {
  std::uniform_real_distribution<double> u(0, 1);
  auto pick = [&](std::initializer_list<double> v) {
    return *(v.begin() + std::uniform_int_distribution<int>(0, int(v.size()) - 1)(rng));
  };
  Soup s;
  for (int k = 0; k < pieces; ++k) {
    const bool aligned = u(rng) < 0.3;
    const Vector3d dir = aligned ? Vector3d::Unit(std::uniform_int_distribution<int>(0, 2)(rng)) : random_unit(rng);
    // Across the edge: along an axis's part perpendicular to it (where the edge boxes' bound
    // e_c - u_c u is tight) or in a random direction.
    const Vector3d axis = Vector3d::Unit(std::uniform_int_distribution<int>(0, 2)(rng));
    Vector3d side = u(rng) < 0.5 ? Vector3d(axis - axis.dot(dir) * dir) : dir.cross(aligned ? axis : random_unit(rng));
    if (side.norm() < 1e-6) side = dir.unitOrthogonal();
    side.normalize();
    const Vector3d base = origin + 20 * d * Vector3d(k, 0, 0) + 0.1 * d * random_unit(rng);
    const double length = d * pick({0.05, 0.5, 2.0, 10.0});
    const double gap = d * (1 + pick({-1e-3, -1e-9, -1e-14, 1e-14, 1e-9}));
    const double twist = pick({0.0, 1e-15, 1e-10, 1e-6, 1e-3, 0.1});
    const Vector3d other_dir = Eigen::AngleAxisd(twist, side).toRotationMatrix() * dir;
    const Vector3d third = side.cross(dir);
    switch (k % 3) {
      case 0: {  // two nearly parallel edges, `gap` apart across `side`
        const Vector3d p0 = base, p1 = base + length * dir;
        const Vector3d mid = base + 0.5 * length * dir + gap * side;
        const Vector3d q0 = mid - 0.5 * length * other_dir, q1 = mid + 0.5 * length * other_dir;
        s.triangle(p0, p1, p0 + d * third * pick({-3.0, 3.0}));
        s.triangle(q0, q1, q0 + d * third * pick({-3.0, 3.0}));
        break;
      }
      case 1: {  // a point off a face, its foot near an edge of the face (inside or outside)
        // thin faces on both sides of kInteriorBoxFlatFace (1e-4), where the normal is still used
        const double thin = pick({1.0, 1e-3, 2e-4, 1.01e-4, 1e-5});
        const Vector3d a = base, b = base + length * dir, c = base + length * (0.5 * dir + thin * side);
        const Vector3d n = (b - a).cross(c - a).normalized();
        const double t = u(rng), rim = pick({-1e-12, 1e-12, 1e-7});
        const Vector3d foot = a + t * (b - a) + rim * length * (c - a).normalized();
        const Vector3d p = foot + gap * pick({-1.0, 1.0}) * n;
        s.triangle(a, b, c);
        s.triangle(p, p + 5 * d * dir, p + 5 * d * third);
        break;
      }
      default: {  // a needle face and a crossing edge just within reach
        const Vector3d a = base, b = base + length * dir, c = base + length * dir + 1e-9 * d * side;
        s.triangle(a, b, c);
        const Vector3d mid = base + 0.37 * length * dir + gap * third;
        s.triangle(mid - d * side, mid + d * side, mid + 4 * d * third);
        break;
      }
    }
  }
  return s;
}

}  // namespace

TEST(CollisionInteriorBoxes, SelfPairsEqualBruteForceOnAdversarialSoups) {
  const auto seed = loom::test::test_seed(31);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  int vf_total = 0, ee_total = 0;
  for (const double d : {0.01, 1.0})
    for (const Vector3d& origin : {Vector3d(0, 0, 0), Vector3d(1e3, -2e3, 5e2)}) {
      const Soup s = adversarial_soup(rng, d, origin, 90);
      const Eigen::MatrixXd x = s.x();
      col::SweptMesh mesh(s.faces(), int(x.rows()));
      Pairs vf, ee;
      brute_force_self(mesh, x, d, vf, ee);
      const auto found = col::self_proximity(mesh, x, d, true);
      EXPECT_EQ(keys(found, col::ProximityPair::Kind::VertexFace), vf) << "d " << d << " seed " << seed;
      EXPECT_EQ(keys(found, col::ProximityPair::Kind::EdgeEdge), ee) << "d " << d << " seed " << seed;
      vf_total += int(vf.size()), ee_total += int(ee.size());
    }
  // The soups sit on the bounds: many interior pairs just within reach must have been found.
  EXPECT_GT(vf_total, 40);
  EXPECT_GT(ee_total, 40);
}

TEST(CollisionInteriorBoxes, PairsBetweenMeshesEqualBruteForce) {
  const auto seed = loom::test::test_seed(32);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  const double d = 0.01;
  const Soup s = adversarial_soup(rng, d, Vector3d(3, 1, -7), 120);
  // Mesh a holds the first triangle of every piece, mesh b the second.
  Soup sa, sb;
  for (std::size_t i = 0; i < s.points.size(); i += 6) {
    sa.triangle(s.points[i], s.points[i + 1], s.points[i + 2]);
    sb.triangle(s.points[i + 3], s.points[i + 4], s.points[i + 5]);
  }
  const Eigen::MatrixXd xa = sa.x(), xb = sb.x();
  col::SweptMesh a(sa.faces(), int(xa.rows())), b(sb.faces(), int(xb.rows()));
  const col::ProximityBetween found = col::proximity(a, xa, b, xb, d, true);
  Pairs avbf, bvaf, ee;
  for (int v = 0; v < xa.rows(); ++v)
    for (int f = 0; f < xb.rows() / 3; ++f)
      if (kept(col::vertex_face_proximity(at(xa, v), at(xb, 3 * f), at(xb, 3 * f + 1), at(xb, 3 * f + 2)), d)) avbf.push_back({v, f});
  for (int v = 0; v < xb.rows(); ++v)
    for (int f = 0; f < xa.rows() / 3; ++f)
      if (kept(col::vertex_face_proximity(at(xb, v), at(xa, 3 * f), at(xa, 3 * f + 1), at(xa, 3 * f + 2)), d)) bvaf.push_back({v, f});
  for (std::size_t e = 0; e < a.edges().size(); ++e)
    for (std::size_t g = 0; g < b.edges().size(); ++g) {
      const auto& p = a.edges()[e];
      const auto& q = b.edges()[g];
      if (kept(col::edge_edge_proximity(at(xa, p[0]), at(xa, p[1]), at(xb, q[0]), at(xb, q[1])), d)) ee.push_back({int(e), int(g)});
    }
  EXPECT_EQ(keys(found.a_vertex_b_face, col::ProximityPair::Kind::VertexFace), avbf) << "seed " << seed;
  EXPECT_EQ(keys(found.b_vertex_a_face, col::ProximityPair::Kind::VertexFace), bvaf) << "seed " << seed;
  EXPECT_EQ(keys(found.edge_edge, col::ProximityPair::Kind::EdgeEdge), ee) << "seed " << seed;
  EXPECT_GT(avbf.size() + bvaf.size(), 15u);
  EXPECT_GT(ee.size(), 15u);
}

// A fine sheet bent over a cylinder and twisted, with noise: the same kept pairs as brute force,
// and far fewer candidates than with boxes padded by distance / 2 in every direction; one
// vertex-face candidate a face when the sheet lies flat along an axis plane.
TEST(CollisionInteriorBoxes, SmoothSheetKeepsItsPairsWithFewerCandidates) {
  const auto seed = loom::test::test_seed(33);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> noise(-1, 1);
  const double d = 0.01, h = 0.004;
  const int n = 40;
  Eigen::MatrixXd x((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = h * i, v = h * j, r = 0.05, angle = u / r, twist = 0.8 * v;
      const Vector3d bent(r * std::sin(angle), v, r * (1 - std::cos(angle)));
      const Vector3d jitter = 1e-4 * Vector3d(noise(rng), noise(rng), noise(rng));
      x.row(j * (n + 1) + i) = (Eigen::AngleAxisd(twist, Vector3d::UnitY()) * bent + jitter).transpose();
    }
  col::SweptMesh mesh(grid_faces(n, n), int(x.rows()));
  Pairs vf, ee;
  brute_force_self(mesh, x, d, vf, ee);
  const auto found = col::self_proximity(mesh, x, d, true);
  EXPECT_EQ(keys(found, col::ProximityPair::Kind::VertexFace), vf) << "seed " << seed;
  EXPECT_EQ(keys(found, col::ProximityPair::Kind::EdgeEdge), ee) << "seed " << seed;

  mesh.update(x, x, 0.5 * d);
  const col::CandidatePairs wide = col::self_candidate_pairs(mesh);
  mesh.update_interior_proximity(x, d);
  const col::CandidatePairs tight = col::self_candidate_pairs(mesh);
  std::cout << "candidates vf " << wide.vertex_face.size() << " -> " << tight.vertex_face.size() << ", ee "
            << wide.edge_edge.size() << " -> " << tight.edge_edge.size() << "\n";
  EXPECT_GT(wide.vertex_face.size(), 10000u) << "in-plane neighbours within reach";
  EXPECT_LT(tight.vertex_face.size(), wide.vertex_face.size() / 5);
  EXPECT_LT(tight.edge_edge.size(), wide.edge_edge.size() * 2 / 3);

  // Flat and axis-aligned, the prisms are the faces' own boxes grown across the sheet only: a
  // face's box holds just its cell's four corners, of which one is not the face's own, against
  // the 2 (d / h + 1)^2 or so vertices around it with the wide boxes.
  Eigen::MatrixXd flat = x;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) flat.row(j * (n + 1) + i) << h * i, h * j, 0.0;
  mesh.update_interior_proximity(flat, d);
  EXPECT_LE(col::self_candidate_pairs(mesh).vertex_face.size(), std::size_t(mesh.faces().rows()));

  // Boxes left by another update (CCD's, unpadded) are replaced: the same pairs again.
  mesh.update(x, x, 0.0);
  const auto again = col::self_proximity(mesh, x, d, true);
  EXPECT_EQ(keys(again, col::ProximityPair::Kind::VertexFace), vf);
  EXPECT_EQ(keys(again, col::ProximityPair::Kind::EdgeEdge), ee);
}

TEST(CollisionInteriorBoxes, BadInputsThrow) {
  Eigen::MatrixXi faces(1, 3);
  faces << 0, 1, 2;
  col::SweptMesh m(faces, 3);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THROW(m.update_interior_proximity(x, 0.0), loom::Error);
  EXPECT_THROW(m.update_interior_proximity(x, std::nan("")), loom::Error);
  EXPECT_THROW(m.update_interior_proximity(Eigen::MatrixXd::Zero(2, 3), 0.01), loom::Error);
  Eigen::MatrixXd bad = x;
  bad(1, 2) = std::nan("");
  try {
    m.update_interior_proximity(bad, 0.01);
    FAIL() << "a NaN position must throw";
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 1 is not finite"), std::string::npos) << e.what();
  }
}
