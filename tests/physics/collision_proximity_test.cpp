// Proximity: closest points are optimal (against dense sampling and the optimality conditions),
// and the pairs found through the broad phase equal a brute-force search over all pairs.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

namespace col = loom::physics::collision;
using Eigen::Vector3d;

namespace {

using loom::test::grid_faces;

// A grid sheet folded over itself along x = 0.5 with layers `gap` apart, plus noise.
Eigen::MatrixXd folded_sheet(int nx, int ny, double gap, double noise, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(-1, 1);
  Eigen::MatrixXd x((nx + 1) * (ny + 1), 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double u = double(i) / nx;
      const double fold = u <= 0.5 ? u : 1 - u;
      x.row(j * (nx + 1) + i) << fold + noise * d(rng), double(j) / ny + noise * d(rng),
          (u <= 0.5 ? 0 : gap) + noise * d(rng);
    }
  return x;
}

std::vector<std::array<int, 2>> keys(const std::vector<col::ProximityPair>& pairs, col::ProximityPair::Kind kind) {
  std::vector<std::array<int, 2>> k;
  for (const auto& p : pairs)
    if (p.kind == kind) k.push_back({p.first, p.second});
  std::sort(k.begin(), k.end());
  return k;
}

}  // namespace

TEST(CollisionProximity, ClosestPointOnTriangleIsOptimal) {
  const auto seed = loom::test::test_seed(11);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  auto rv = [&] { return Vector3d(d(rng), d(rng), d(rng)); };
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d a = rv(), b = rv(), c = rv(), p = 2 * rv();
    const Vector3d w = col::closest_point_triangle(p, a, b, c);
    EXPECT_GE(w.minCoeff(), 0);
    EXPECT_NEAR(w.sum(), 1, 1e-12);
    const double best = (p - (w[0] * a + w[1] * b + w[2] * c)).norm();
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; i + j <= 40; ++j) {
        const double u = i / 40.0, v = j / 40.0;
        ASSERT_LE(best, (p - ((1 - u - v) * a + u * b + v * c)).norm() + 1e-12) << "trial " << trial << " seed " << seed;
      }
  }
}

TEST(CollisionProximity, ClosestPointsOfSegmentsAreOptimal) {
  const auto seed = loom::test::test_seed(12);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  auto rv = [&] { return Vector3d(d(rng), d(rng), d(rng)); };
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d p0 = rv(), q0 = rv(), q1 = rv();
    // Every 4th case is parallel, every 7th has a point segment.
    const Vector3d p1 = trial % 4 == 0 ? Vector3d(p0 + 0.7 * (q1 - q0)) : trial % 7 == 0 ? p0 : rv();
    const auto st = col::closest_points_segments(p0, p1, q0, q1);
    ASSERT_TRUE(st[0] >= 0 && st[0] <= 1 && st[1] >= 0 && st[1] <= 1);
    const double best = ((p0 + st[0] * (p1 - p0)) - (q0 + st[1] * (q1 - q0))).norm();
    for (int i = 0; i <= 50; ++i)
      for (int j = 0; j <= 50; ++j) {
        const double s = i / 50.0, t = j / 50.0;
        ASSERT_LE(best, ((p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0))).norm() + 1e-12)
            << "trial " << trial << " seed " << seed;
      }
  }
}

TEST(CollisionProximity, WeightsNormalAndDistanceAgree) {
  const auto vf = col::vertex_face_proximity({0.2, 0.3, 0.004}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NEAR(vf.distance, 0.004, 1e-15);
  EXPECT_NEAR(vf.normal.z(), 1, 1e-12);
  EXPECT_NEAR(vf.weights[2], -0.2, 1e-12);
  EXPECT_NEAR(vf.weights[3], -0.3, 1e-12);
  // Below the face: the normal is the face normal turned towards the vertex.
  const auto below = col::vertex_face_proximity({0.2, 0.3, -0.001}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NEAR(below.normal.z(), -1, 1e-12);
  // On the face (distance at rounding level): still the face normal, not rounding noise.
  const auto on = col::vertex_face_proximity({0.2, 0.3, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_LT(on.distance, 1e-15);
  EXPECT_NEAR(std::abs(on.normal.z()), 1, 1e-12);
  // Closest to a corner: the separation direction.
  const auto corner = col::vertex_face_proximity({-0.003, -0.004, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NEAR(corner.normal.x(), -0.6, 1e-12);
  EXPECT_NEAR(corner.normal.y(), -0.8, 1e-12);
  const auto ee = col::edge_edge_proximity({0, 0, 0}, {1, 0, 0}, {0.25, -1, 0.003}, {0.25, 1, 0.003});
  EXPECT_NEAR(ee.distance, 0.003, 1e-15);
  EXPECT_NEAR(ee.normal.z(), -1, 1e-12);
  EXPECT_NEAR(ee.weights[1], 0.25, 1e-12);
  EXPECT_NEAR(ee.weights[3], -0.5, 1e-12);
}

TEST(CollisionProximity, SelfPairsEqualBruteForce) {
  const auto seed = loom::test::test_seed(13);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  loom::physics::CollisionParams params;
  const double distance = col::proximity_distance(params);
  for (int trial = 0; trial < 3; ++trial) {
    const int nx = 12, ny = 6 + trial;
    const Eigen::MatrixXd x = folded_sheet(nx, ny, 0.8 * distance, 0.002, rng);
    col::SweptMesh mesh(grid_faces(nx, ny), int(x.rows()));
    const auto found = col::self_proximity(mesh, x, distance);
    std::vector<std::array<int, 2>> vf, ee;
    const auto& F = mesh.faces();
    for (int v = 0; v < x.rows(); ++v)
      for (int f = 0; f < F.rows(); ++f) {
        if (F(f, 0) == v || F(f, 1) == v || F(f, 2) == v) continue;
        const auto p = col::vertex_face_proximity(x.row(v).transpose(), x.row(F(f, 0)).transpose(),
                                                  x.row(F(f, 1)).transpose(), x.row(F(f, 2)).transpose());
        if (p.distance < distance) vf.push_back({v, f});
      }
    const auto& E = mesh.edges();
    for (std::size_t e = 0; e < E.size(); ++e)
      for (std::size_t g = e + 1; g < E.size(); ++g) {
        if (E[e][0] == E[g][0] || E[e][0] == E[g][1] || E[e][1] == E[g][0] || E[e][1] == E[g][1]) continue;
        const auto p = col::edge_edge_proximity(x.row(E[e][0]).transpose(), x.row(E[e][1]).transpose(),
                                                x.row(E[g][0]).transpose(), x.row(E[g][1]).transpose());
        if (p.distance < distance) ee.push_back({int(e), int(g)});
      }
    EXPECT_EQ(keys(found, col::ProximityPair::Kind::VertexFace), vf) << "trial " << trial << " seed " << seed;
    EXPECT_EQ(keys(found, col::ProximityPair::Kind::EdgeEdge), ee) << "trial " << trial << " seed " << seed;
    EXPECT_GT(vf.size(), 20u) << "the fold should bring layers within the distance";
    EXPECT_GT(ee.size(), 20u);
    for (const auto& p : found) {
      Vector3d sep = Vector3d::Zero();
      for (int k = 0; k < 4; ++k) sep += p.weights[k] * x.row(p.vertices[k]).transpose();
      EXPECT_NEAR(sep.norm(), p.distance, 1e-14);
      EXPECT_NEAR(p.normal.norm(), 1, 1e-12);
      EXPECT_LT(p.distance, distance);
    }
  }
}

// Self pairs with interior closest points only (CollisionParams::self_pairs_interior_only): a flat
// fine sheet has many in-plane pairs two rings away and none with interior closest points; on a
// folded sheet the kept pairs are exactly the brute-force pairs whose weights are interior.
TEST(CollisionProximity, InteriorOnlySelfPairs) {
  const auto seed = loom::test::test_seed(15);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  const double distance = 0.01;
  const int n = 12;
  Eigen::MatrixXd flat((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) flat.row(j * (n + 1) + i) << 0.008 * i, 0.008 * j, 0.0;
  col::SweptMesh fm(grid_faces(n, n), int(flat.rows()));
  EXPECT_GT(col::self_proximity(fm, flat, distance, false).size(), 100u) << "in-plane neighbours are in range";
  EXPECT_EQ(col::self_proximity(fm, flat, distance, true).size(), 0u);

  const Eigen::MatrixXd x = folded_sheet(40, 8, 0.5 * distance, 0.001, rng);
  col::SweptMesh mesh(grid_faces(40, 8), int(x.rows()));
  const auto all = col::self_proximity(mesh, x, distance, false);
  const auto kept = col::self_proximity(mesh, x, distance, true);
  std::vector<std::array<int, 2>> expect_vf, expect_ee;
  for (const auto& p : all) {
    const auto& w = p.weights;
    const bool vf = p.kind == col::ProximityPair::Kind::VertexFace;
    const bool interior = vf ? (w[1] < 0 && w[2] < 0 && w[3] < 0) : (w[0] > 0 && w[1] > 0 && w[2] < 0 && w[3] < 0);
    if (interior) (vf ? expect_vf : expect_ee).push_back({p.first, p.second});
  }
  std::sort(expect_vf.begin(), expect_vf.end());
  std::sort(expect_ee.begin(), expect_ee.end());
  EXPECT_EQ(keys(kept, col::ProximityPair::Kind::VertexFace), expect_vf) << "seed " << seed;
  EXPECT_EQ(keys(kept, col::ProximityPair::Kind::EdgeEdge), expect_ee) << "seed " << seed;
  EXPECT_GT(expect_vf.size(), 100u) << "the fold's layers face each other";
  EXPECT_LT(kept.size(), all.size()) << "in-plane pairs were dropped";
  for (const auto& p : kept) EXPECT_GT(std::abs(p.normal.z()), 0.9) << "kept pairs act across the layers";
}

TEST(CollisionProximity, ClothObstaclePairsEqualBruteForce) {
  const auto seed = loom::test::test_seed(14);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  const double distance = 0.01;
  const int nx = 10, ny = 10;
  Eigen::MatrixXd cloth((nx + 1) * (ny + 1), 3), body(16, 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) cloth.row(j * (nx + 1) + i) << i / 10.0, j / 10.0, 0.006 * d(rng);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) body.row(j * 4 + i) << i / 3.0 + 0.01 * d(rng), j / 3.0 + 0.01 * d(rng), -0.004;
  col::SweptMesh a(grid_faces(nx, ny), int(cloth.rows())), b(grid_faces(3, 3), 16);
  const auto found = col::proximity(a, cloth, b, body, distance);
  std::vector<std::array<int, 2>> avbf, bvaf, ee;
  for (int v = 0; v < cloth.rows(); ++v)
    for (int f = 0; f < b.faces().rows(); ++f) {
      const auto& F = b.faces();
      if (col::vertex_face_proximity(cloth.row(v).transpose(), body.row(F(f, 0)).transpose(), body.row(F(f, 1)).transpose(),
                                     body.row(F(f, 2)).transpose()).distance < distance)
        avbf.push_back({v, f});
    }
  for (int v = 0; v < body.rows(); ++v)
    for (int f = 0; f < a.faces().rows(); ++f) {
      const auto& F = a.faces();
      if (col::vertex_face_proximity(body.row(v).transpose(), cloth.row(F(f, 0)).transpose(),
                                     cloth.row(F(f, 1)).transpose(), cloth.row(F(f, 2)).transpose()).distance < distance)
        bvaf.push_back({v, f});
    }
  for (std::size_t e = 0; e < a.edges().size(); ++e)
    for (std::size_t g = 0; g < b.edges().size(); ++g) {
      const auto& p = a.edges()[e];
      const auto& q = b.edges()[g];
      if (col::edge_edge_proximity(cloth.row(p[0]).transpose(), cloth.row(p[1]).transpose(), body.row(q[0]).transpose(),
                                   body.row(q[1]).transpose()).distance < distance)
        ee.push_back({int(e), int(g)});
    }
  EXPECT_EQ(keys(found.a_vertex_b_face, col::ProximityPair::Kind::VertexFace), avbf);
  EXPECT_EQ(keys(found.b_vertex_a_face, col::ProximityPair::Kind::VertexFace), bvaf);
  EXPECT_EQ(keys(found.edge_edge, col::ProximityPair::Kind::EdgeEdge), ee);
  EXPECT_GT(avbf.size(), 10u);
  EXPECT_GT(bvaf.size(), 3u);
  EXPECT_GT(ee.size(), 10u);
}

// The unit normal of face f at x, as the filter of self_proximity defines it.
Vector3d face_normal(const Eigen::MatrixXi& faces, const Eigen::MatrixXd& x, int f) {
  const Vector3d a = x.row(faces(f, 0)).transpose(), b = x.row(faces(f, 1)).transpose(), c = x.row(faces(f, 2)).transpose();
  return (b - a).cross(c - a).normalized();
}

// Whether an edge-edge pair passes the normal test with cosine c, by brute force over the face
// list: kept if a face at either edge has zero area or |n . N| >= c, else dropped if a face at
// one edge and a face at the other have |N_a . N_b| >= c.
bool passes_normal_test(const col::ProximityPair& p, const Eigen::MatrixXi& faces, const Eigen::MatrixXd& x, double c) {
  std::vector<Vector3d> at_a, at_b;
  for (int f = 0; f < faces.rows(); ++f) {
    int shared_a = 0, shared_b = 0;
    for (int k = 0; k < 3; ++k) {
      shared_a += faces(f, k) == p.vertices[0] || faces(f, k) == p.vertices[1];
      shared_b += faces(f, k) == p.vertices[2] || faces(f, k) == p.vertices[3];
    }
    const Vector3d n = face_normal(faces, x, f);
    if ((shared_a == 2 || shared_b == 2) && (!n.allFinite() || n.isZero() || std::abs(n.dot(p.normal)) >= c)) return true;
    if (shared_a == 2) at_a.push_back(n);
    if (shared_b == 2) at_b.push_back(n);
  }
  for (const Vector3d& a : at_a)
    for (const Vector3d& b : at_b)
      if (std::abs(a.dot(b)) >= c) return false;
  return true;
}

// A smoothly bent sheet whose edges (6 mm, diagonals 8.5 mm) are shorter than the proximity
// distance (10 mm): nearly parallel neighbouring edges have interior closest points in range,
// joined in the tangent plane; the normal test (CollisionParams::self_edge_pair_normal_cosine)
// drops every one of them and no vertex-face pair.
TEST(CollisionProximity, EdgeNormalTestDropsTangentPairsOfABentSheet) {
  const auto seed = loom::test::test_seed(16);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  const double distance = 0.01, h = 0.006, radius = 0.05;
  const int n = 24;
  Eigen::MatrixXd x((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double a = h * i / radius;  // around a cylinder along y
      x.row(j * (n + 1) + i) << radius * std::sin(a), h * j + 1e-4 * d(rng), radius * (1 - std::cos(a)) + 1e-4 * d(rng);
    }
  const Eigen::MatrixXi faces = grid_faces(n, n);
  col::SweptMesh mesh(faces, int(x.rows()));
  const auto all = col::self_proximity(mesh, x, distance, true, 0.0);
  const auto kept = col::self_proximity(mesh, x, distance, true, 0.5);
  EXPECT_GT(keys(all, col::ProximityPair::Kind::EdgeEdge).size(), 50u) << "seed " << seed;
  EXPECT_EQ(keys(kept, col::ProximityPair::Kind::EdgeEdge).size(), 0u) << "seed " << seed;
  EXPECT_EQ(keys(kept, col::ProximityPair::Kind::VertexFace), keys(all, col::ProximityPair::Kind::VertexFace));
  for (const auto& p : all) {
    if (p.kind != col::ProximityPair::Kind::EdgeEdge) continue;
    EXPECT_FALSE(passes_normal_test(p, faces, x, 0.5)) << "pair " << p.first << " " << p.second;
  }
}

// On a folded sheet, and on a strip standing edge-on over a sheet (one mesh, two components),
// the pairs kept with the normal test are exactly those of the unfiltered search that pass it
// by brute force. Across the layers (by which layer, or component, each edge's vertices are on)
// the test drops only pairs of nearly parallel edges, whose cross product, and so normal, is
// ill-conditioned (the layers' vertex-face pairs, all kept, carry that contact), and keeps more
// than 20.
TEST(CollisionProximity, EdgeNormalTestKeepsContactsAcrossLayersAndEdgeOn) {
  const auto seed = loom::test::test_seed(17);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  const double distance = 0.01, c = 0.5;
  // the folded sheet: 40 x 8 cells of 25 mm x 125 mm
  const Eigen::MatrixXd folded = folded_sheet(40, 8, 0.5 * distance, 0.001, rng);
  // a 20 x 20 sheet of 5 mm cells at z = 0 and, 3 mm above it, a vertical strip of 10 x 2 cells
  // running diagonally across it
  const int n = 20, sx = 10, sz = 2;
  Eigen::MatrixXd sheet((n + 1) * (n + 1) + (sx + 1) * (sz + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) sheet.row(j * (n + 1) + i) << 0.005 * i, 0.005 * j, 2e-4 * d(rng);
  const int first = (n + 1) * (n + 1);
  for (int j = 0; j <= sz; ++j)
    for (int i = 0; i <= sx; ++i) {
      const double u = 0.01 + 0.008 * i;
      sheet.row(first + j * (sx + 1) + i) << u, 0.7 * u + 0.01, 0.003 + 0.005 * j + 2e-4 * d(rng);
    }
  Eigen::MatrixXi two(2 * n * n + 2 * sx * sz, 3);
  two << grid_faces(n, n), (grid_faces(sx, sz).array() + first).matrix();
  const std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>> cases = {{folded, grid_faces(40, 8)}, {sheet, two}};
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const auto& [x, faces] = cases[k];
    col::SweptMesh mesh(faces, int(x.rows()));
    const auto all = col::self_proximity(mesh, x, distance, true, 0.0);
    const auto kept = col::self_proximity(mesh, x, distance, true, c);
    // layer of a vertex: folded sheet, its column past the fold (41 columns, fold at 20); else the strip
    const auto layer = [&](int v) { return k == 0 ? (v % 41 > 20 ? 1 : v % 41 < 20 ? 0 : -1) : v >= first ? 1 : 0; };
    std::vector<std::array<int, 2>> expect;
    int across = 0;
    for (const auto& p : all) {
      if (p.kind != col::ProximityPair::Kind::EdgeEdge) continue;
      const bool passes = passes_normal_test(p, faces, x, c);
      if (passes) expect.push_back({p.first, p.second});
      const int la = layer(p.vertices[0]), lb = layer(p.vertices[2]);
      if (la < 0 || lb < 0 || la != layer(p.vertices[1]) || lb != layer(p.vertices[3]) || la == lb) continue;
      const Vector3d d1 = x.row(p.vertices[1]) - x.row(p.vertices[0]), d2 = x.row(p.vertices[3]) - x.row(p.vertices[2]);
      if (passes) ++across;
      else EXPECT_LT(d1.cross(d2).norm(), 0.3 * d1.norm() * d2.norm()) << "case " << k << ": dropped a contact across layers";
    }
    std::sort(expect.begin(), expect.end());
    EXPECT_EQ(keys(kept, col::ProximityPair::Kind::EdgeEdge), expect) << "case " << k << " seed " << seed;
    EXPECT_EQ(keys(kept, col::ProximityPair::Kind::VertexFace), keys(all, col::ProximityPair::Kind::VertexFace));
    EXPECT_GT(across, 20) << "case " << k << ": contacts across layers / edge-on, seed " << seed;
  }
}

// Two triangles, one edge of each 4 mm apart with interior closest points, normal c = 0.5:
//  - in one plane, the edges nearly parallel and tilted out of it against each other: the normal
//    is tangent to both faces, which are alike oriented: dropped (kept with c = 0);
//  - the same with the second face of zero area: kept;
//  - boundary edges of two perpendicular fins crossing (normal along neither fin): kept.
TEST(CollisionProximity, EdgeNormalTestDropsOnlyTangentPairsOfAlikeFaces) {
  Eigen::MatrixXi faces(2, 3);
  faces << 0, 1, 2, 3, 4, 5;
  const auto edge_pairs = [&](const Eigen::MatrixXd& x, double c) {
    col::SweptMesh mesh(faces, 6);
    return keys(col::self_proximity(mesh, x, 0.01, true, c), col::ProximityPair::Kind::EdgeEdge).size();
  };
  Eigen::MatrixXd flat(6, 3), degenerate, fins(6, 3);
  flat << 0, 0, 0, 1, 0, 0, 0.5, -0.5, 0, 0.2, 0.004, -0.0003, 0.8, 0.004, 0.0003, 0.5, 0.5, 0;
  degenerate = flat;
  degenerate.row(5) << 0.5, 0.004, 0;  // on the line of its face's other two corners
  fins << 0, 0, 0, 1, 0, 0, 0.5, 0, -0.5, 0.5, -0.5, 0.004, 0.5, 0.5, 0.004, 0.5, 0, 0.5;
  EXPECT_EQ(edge_pairs(flat, 0.0), 1u);
  EXPECT_EQ(edge_pairs(flat, 0.5), 0u);
  EXPECT_EQ(edge_pairs(degenerate, 0.0), 1u);
  EXPECT_EQ(edge_pairs(degenerate, 0.5), 1u);
  EXPECT_EQ(edge_pairs(fins, 0.0), 1u);
  EXPECT_EQ(edge_pairs(fins, 0.5), 1u);
}

TEST(CollisionProximity, BadEdgeNormalCosineThrows) {
  col::SweptMesh m(grid_faces(1, 1), 4);
  const Eigen::MatrixXd x = Eigen::MatrixXd::Zero(4, 3);
  for (const double c : {-0.1, 1.5, std::nan("")}) {
    try {
      col::self_proximity(m, x, 0.01, true, c);
      ADD_FAILURE() << "accepted cosine " << c;
    } catch (const loom::Error& e) {
      EXPECT_NE(std::string(e.what()).find("normal cosine must be in [0, 1]"), std::string::npos) << e.what();
    }
  }
}

TEST(CollisionProximity, BadDistanceThrows) {
  Eigen::MatrixXi faces(1, 3);
  faces << 0, 1, 2;
  col::SweptMesh m(faces, 3);
  EXPECT_THROW(col::self_proximity(m, Eigen::MatrixXd::Zero(3, 3), 0.0), loom::Error);
  EXPECT_THROW(col::self_proximity(m, Eigen::MatrixXd::Zero(3, 3), std::nan("")), loom::Error);
}
