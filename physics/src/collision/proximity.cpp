// Closest points and proximity pairs (see proximity.hpp).
#include "loom/physics/collision/proximity.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::physics::collision {

using Eigen::Vector3d;

Eigen::Vector2d closest_points_segments(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0,
                                        const Vector3d& q1) {
  // Ericson, Real-Time Collision Detection §5.1.9, with the degenerate (point) segments.
  const Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= 0 && e <= 0) return {0, 0};
  if (a <= 0) return {0, std::clamp(f / e, 0.0, 1.0)};
  const double c = d1.dot(r);
  if (e <= 0) return {std::clamp(-c / a, 0.0, 1.0), 0};
  const double b = d1.dot(d2), denom = a * e - b * b;
  double s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0, s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1, s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return {s, t};
}

namespace {

// The contact normal: when the closest points are interior (`interior`) the plane normal
// `plane` (face normal, or cross product of the edges) oriented along the separation, which
// stays well defined as the distance goes to zero; else the separation direction; +z if both
// vanish.
Vector3d contact_normal(const Vector3d& separation, const Vector3d& plane, bool interior) {
  const double m = plane.norm();
  if (interior && m > 0) return separation.dot(plane) < 0 ? Vector3d(-plane / m) : Vector3d(plane / m);
  const double n = separation.norm();
  if (n > 0) return separation / n;
  return m > 0 ? Vector3d(plane / m) : Vector3d(0, 0, 1);
}

}  // namespace

ProximityPair vertex_face_proximity(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d w = closest_point_triangle(p, a, b, c);
  ProximityPair pair;
  pair.kind = ProximityPair::Kind::VertexFace;
  pair.weights = {1, -w[0], -w[1], -w[2]};
  const Vector3d separation = p - (w[0] * a + w[1] * b + w[2] * c);
  pair.distance = separation.norm();
  pair.interior = w.minCoeff() > 0;
  pair.normal = contact_normal(separation, (b - a).cross(c - a), pair.interior);
  return pair;
}

ProximityPair edge_edge_proximity(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1) {
  return edge_edge_proximity(p0, p1, q0, q1, closest_points_segments(p0, p1, q0, q1));
}

ProximityPair edge_edge_proximity(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1,
                                  const Eigen::Vector2d& st) {
  const double s = st[0], t = st[1];
  ProximityPair pair;
  pair.kind = ProximityPair::Kind::EdgeEdge;
  pair.weights = {1 - s, s, -(1 - t), -t};
  const Vector3d separation = (p0 + s * (p1 - p0)) - (q0 + t * (q1 - q0));
  pair.distance = separation.norm();
  pair.interior = interior_parameters(st);
  pair.normal = contact_normal(separation, (p1 - p0).cross(q1 - q0), pair.interior);
  return pair;
}

namespace {

Vector3d at(const Eigen::MatrixXd& x, int i) { return x.row(i).transpose(); }

void check_distance(double distance) {
  if (!(distance > 0) || !std::isfinite(distance)) throw Error("proximity: distance must be positive and finite");
}

// The edge-edge pair of segments p0-p1 and q0-q1, or none when `interior_only` and its closest
// points are not interior (decided from the parameters, before the rest of the pair).
std::optional<ProximityPair> edge_pair(const Vector3d& p0, const Vector3d& p1, const Vector3d& q0, const Vector3d& q1,
                                       bool interior_only) {
  const Eigen::Vector2d st = closest_points_segments(p0, p1, q0, q1);
  if (interior_only && !interior_parameters(st)) return std::nullopt;
  return edge_edge_proximity(p0, p1, q0, q1, st);
}

// Candidates per chunk of the parallel narrow phase (closest points of one pair each).
constexpr std::size_t kPairChunk = 512;

// The candidates closer than `distance`, in candidate order, appended to `out`; the closest
// points of the candidates are computed in parallel (core/parallel.hpp).
void vf_pairs(const SweptMesh& vm, const Eigen::MatrixXd& xv, const SweptMesh& fm, const Eigen::MatrixXd& xf,
              const std::vector<std::array<int, 2>>& candidates, double distance, bool interior_only,
              std::vector<ProximityPair>& out) {
  const std::vector<ProximityPair> found = core::parallel_collect<ProximityPair>(
      candidates.size(),
      [&](std::size_t k, std::vector<ProximityPair>& chunk) {
        const auto& [v, f] = candidates[k];
        const int a = fm.faces()(f, 0), b = fm.faces()(f, 1), c = fm.faces()(f, 2);
        ProximityPair p = vertex_face_proximity(at(xv, v), at(xf, a), at(xf, b), at(xf, c));
        if (p.distance >= distance || (interior_only && !p.interior)) return;
        p.first = v, p.second = f, p.vertices = {v, a, b, c};
        chunk.push_back(p);
      },
      kPairChunk);
  out.insert(out.end(), found.begin(), found.end());
}

void ee_pairs(const SweptMesh& ma, const Eigen::MatrixXd& xa, const SweptMesh& mb, const Eigen::MatrixXd& xb,
              const std::vector<std::array<int, 2>>& candidates, double distance, bool interior_only,
              std::vector<ProximityPair>& out) {
  const std::vector<ProximityPair> found = core::parallel_collect<ProximityPair>(
      candidates.size(),
      [&](std::size_t k, std::vector<ProximityPair>& chunk) {
        const auto& [e, g] = candidates[k];
        const auto& ea = ma.edges()[e];
        const auto& eb = mb.edges()[g];
        std::optional<ProximityPair> pair = edge_pair(at(xa, ea[0]), at(xa, ea[1]), at(xb, eb[0]), at(xb, eb[1]), interior_only);
        if (!pair || pair->distance >= distance) return;
        ProximityPair& p = *pair;
        p.first = e, p.second = g, p.vertices = {ea[0], ea[1], eb[0], eb[1]};
        chunk.push_back(p);
      },
      kPairChunk);
  out.insert(out.end(), found.begin(), found.end());
}

// Unit normals of the faces at x, zero for a face of zero area, in parallel.
std::vector<Vector3d> unit_face_normals(const Eigen::MatrixXi& faces, const Eigen::MatrixXd& x) {
  std::vector<Vector3d> n(static_cast<std::size_t>(faces.rows()));
  core::parallel_for(
      n.size(),
      [&](std::size_t f) {
        const auto i = static_cast<Eigen::Index>(f);
        const Vector3d a = at(x, faces(i, 0));
        const Vector3d c = (at(x, faces(i, 1)) - a).cross(at(x, faces(i, 2)) - a);
        const double m = c.norm();
        n[f] = m > 0 ? Vector3d(c / m) : Vector3d::Zero();
      },
      kPairChunk);
  return n;
}

}  // namespace

std::vector<ProximityPair> self_proximity(SweptMesh& mesh, const Eigen::MatrixXd& x, double distance,
                                          bool interior_only, double edge_normal_cosine) {
  check_distance(distance);
  if (!(edge_normal_cosine >= 0 && edge_normal_cosine <= 1))
    throw Error("self proximity: the edge-pair normal cosine must be in [0, 1]");
  // Boxes of primitives closer than `distance` overlap; interior pairs need only the tighter
  // boxes of update_interior_proximity.
  if (interior_only)
    mesh.update_interior_proximity(x, distance);
  else
    mesh.update(x, x, 0.5 * distance);
  // The narrow phase's own test, applied during the traversal: vf_pairs and ee_pairs below then
  // see only the pairs they keep, in the same order, so the result is that of the unfiltered
  // candidates (their proximity is recomputed for the few kept).
  const auto keep = [&](const ProximityPair& p) { return !(p.distance >= distance || (interior_only && !p.interior)); };
  const auto& faces = mesh.faces();
  const auto& edges = mesh.edges();
  const std::vector<Vector3d> normals = edge_normal_cosine > 0 ? unit_face_normals(faces, x) : std::vector<Vector3d>();
  // Whether an edge-edge pair is kept: its normal is not tangent to every face at both edges,
  // or the faces at the two edges are differently oriented (no two within acos(c)).
  const auto across = [&](const ProximityPair& p, int e, int g) {
    if (!(edge_normal_cosine > 0)) return true;
    const std::vector<int>& start = mesh.edge_face_start();
    const auto normal = [&](int k) -> const Vector3d& {
      return normals[static_cast<std::size_t>(mesh.edge_faces()[static_cast<std::size_t>(k)])];
    };
    for (const int edge : {e, g})
      for (int k = start[edge]; k < start[edge + 1]; ++k)
        if (normal(k).isZero() || std::abs(normal(k).dot(p.normal)) >= edge_normal_cosine) return true;
    for (int i = start[e]; i < start[e + 1]; ++i)
      for (int j = start[g]; j < start[g + 1]; ++j)
        if (std::abs(normal(i).dot(normal(j))) >= edge_normal_cosine) return false;  // one sheet, joined in its tangent plane
    return true;
  };
  const CandidatePairs c = self_candidate_pairs(
      mesh,
      [&](int v, int f) { return keep(vertex_face_proximity(at(x, v), at(x, faces(f, 0)), at(x, faces(f, 1)), at(x, faces(f, 2)))); },
      [&](int e, int g) {
        const std::optional<ProximityPair> p = edge_pair(at(x, edges[e][0]), at(x, edges[e][1]), at(x, edges[g][0]), at(x, edges[g][1]), interior_only);
        return p && keep(*p) && across(*p, e, g);
      });
  std::vector<ProximityPair> out;
  vf_pairs(mesh, x, mesh, x, c.vertex_face, distance, interior_only, out);
  ee_pairs(mesh, x, mesh, x, c.edge_edge, distance, interior_only, out);
  return out;
}

ProximityBetween proximity(SweptMesh& a, const Eigen::MatrixXd& xa, SweptMesh& b, const Eigen::MatrixXd& xb,
                           double distance, bool interior_only) {
  check_distance(distance);
  if (interior_only) {
    a.update_interior_proximity(xa, distance);
    b.update_interior_proximity(xb, distance);
  } else {
    a.update(xa, xa, 0.5 * distance);
    b.update(xb, xb, 0.5 * distance);
  }
  const CandidatePairs c = candidate_pairs(a, b);
  ProximityBetween out;
  vf_pairs(a, xa, b, xb, c.vertex_face, distance, interior_only, out.a_vertex_b_face);
  std::vector<std::array<int, 2>> flipped;
  for (const auto& [f, v] : c.face_vertex) flipped.push_back({v, f});
  std::sort(flipped.begin(), flipped.end());
  vf_pairs(b, xb, a, xa, flipped, distance, interior_only, out.b_vertex_a_face);
  ee_pairs(a, xa, b, xb, c.edge_edge, distance, interior_only, out.edge_edge);
  return out;
}

}  // namespace loom::physics::collision
