#pragma once
// Proximity (METHOD.md §5): vertex-face and edge-edge pairs closer than a distance (2 x
// repulsion_thickness), with closest points as barycentric weights and a contact normal, for the
// constraint g = n . sum_k w_k x_k - d >= 0. CGAL-free.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "loom/core/closest_point.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/params.hpp"

namespace loom::physics::collision {

// METHOD.md §5: proximity pairs are searched within 2 x repulsion_thickness.
inline double proximity_distance(const CollisionParams& p) { return 2.0 * p.repulsion_thickness; }

// Closest point of triangle (a, b, c) to p, as barycentric weights of a, b, c (>= 0, sum 1).
using core::closest_point_triangle;
// Closest points of segments p0-p1 and q0-q1: parameters (s, t) in [0, 1] of p0 + s (p1 - p0) and
// q0 + t (q1 - q0).
Eigen::Vector2d closest_points_segments(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                        const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

struct ProximityPair {
  enum class Kind { VertexFace, EdgeEdge } kind = Kind::VertexFace;
  // VF: (vertex, face) indices; EE: indices into SweptMesh::edges() of the two meshes.
  int first = -1, second = -1;
  // Which mesh each of the four vertices belongs to is given by the query: VF vertices are
  // (vertex, face corners...), EE (edge a ends, edge b ends).
  std::array<int, 4> vertices{};
  // Closest-point weights: sum_k weights[k] x[vertices[k]] is the separation vector
  // (VF: 1, -b0, -b1, -b2; EE: 1-s, s, -(1-t), -t).
  std::array<double, 4> weights{};
  double distance = 0;       // |separation|
  bool interior = false;     // closest points strictly inside both primitives (VF: the face; EE: both segments)
  Eigen::Vector3d normal;    // unit: the separation direction, or the face / edge-cross normal
                             // (oriented along the separation) when the distance is 0
};

// Pairs within one mesh (adjacent primitives skipped), positions x (n x 3). Updates the mesh's
// boxes to x padded by distance/2, or with `interior_only` to the tighter boxes of
// SweptMesh::update_interior_proximity (the same pairs, fewer candidates). With
// `interior_only`, only pairs whose closest points lie strictly inside both primitives are kept
// (VF: projection inside the face; EE: inside both segments): within a cloth a pair with a
// closest point on a primitive's boundary is mostly an in-plane neighbour two rings away, and
// any out-of-plane contact there is also the interior pair of a neighbouring primitive
// (CollisionParams::self_pairs_interior_only).
//
// With `edge_normal_cosine` c > 0, an edge-edge pair is dropped when its contact normal n is
// tangent to the faces at both of its edges (|n . N_f| < c for the unit normal N_f of every face
// incident to either edge) and some face at one edge and some face at the other are alike
// oriented (|N_a . N_b| >= c): the two edges are then neighbours on one sheet, joined in its
// tangent plane. Two nearly parallel edges of a smoothly bent sheet whose edges are shorter than
// `distance` are such pairs, and a repulsion between them would only stretch the sheet
// (CollisionParams::self_edge_pair_normal_cosine). Two layers in contact, a sheet folded onto
// itself and an edge meeting a sheet edge-on have n along some face's normal, and two boundary
// edges of differently oriented sheets crossing each other have unlike faces: all kept. A face
// of zero area counts as not tangent (the pair is kept). Vertex-face pairs always pass: an
// interior pair's normal is its face's. c must be in [0, 1].
std::vector<ProximityPair> self_proximity(SweptMesh& mesh, const Eigen::MatrixXd& x, double distance,
                                          bool interior_only = false, double edge_normal_cosine = 0.0);
// Pairs between mesh a (positions xa) and mesh b (xb): VF with a's vertices and b's faces,
// then b's vertices against a's faces (`first` is then b's vertex, `second` a's face, and the
// returned `vertices` index b then a), then EE (a's edge, b's edge).
struct ProximityBetween {
  std::vector<ProximityPair> a_vertex_b_face, b_vertex_a_face, edge_edge;
};
ProximityBetween proximity(SweptMesh& a, const Eigen::MatrixXd& xa, SweptMesh& b, const Eigen::MatrixXd& xb,
                           double distance, bool interior_only = false);

// One pair's closest points (no distance filter).
ProximityPair vertex_face_proximity(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c);
ProximityPair edge_edge_proximity(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                  const Eigen::Vector3d& q1);
// The same pair from the segments' closest-point parameters st = closest_points_segments(p0, p1,
// q0, q1), so that a caller can test st (interior or not) before the rest is computed.
ProximityPair edge_edge_proximity(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                  const Eigen::Vector3d& q1, const Eigen::Vector2d& st);
// Whether closest-point parameters are inside both segments (ProximityPair::interior).
inline bool interior_parameters(const Eigen::Vector2d& st) { return st[0] > 0 && st[0] < 1 && st[1] > 0 && st[1] < 1; }

}  // namespace loom::physics::collision
