// Predictive, one-pair-per-primitive cloth-obstacle proximity (see obstacle_proximity.hpp).
#include "loom/physics/collision/obstacle_proximity.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::physics::collision {

using Eigen::Vector3d;

namespace {

Vector3d at(const Eigen::MatrixXd& x, int i) { return x.row(i).transpose(); }

// Candidates per chunk of the parallel closest-point computation.
constexpr std::size_t kPairChunk = 512;

// The best (nearest) pair found so far for each cloth primitive.
class Nearest {
 public:
  explicit Nearest(std::size_t n) : pairs_(n), distance_(n, std::numeric_limits<double>::infinity()) {}
  void offer(int primitive, const ProximityPair& p) {
    if (p.distance < distance_[primitive]) distance_[primitive] = p.distance, pairs_[primitive] = p;
  }
  // In primitive order (reproducible), the primitives that found a pair.
  std::vector<ProximityPair> collect() const {
    std::vector<ProximityPair> out;
    for (std::size_t i = 0; i < pairs_.size(); ++i)
      if (std::isfinite(distance_[i])) out.push_back(pairs_[i]);
    return out;
  }

 private:
  std::vector<ProximityPair> pairs_;
  std::vector<double> distance_;
};

}  // namespace

ProximityBetween obstacle_proximity(SweptMesh& cloth, const Eigen::MatrixXd& x, SweptMesh& obstacle,
                                    const ObstacleSurface& surface, const Eigen::MatrixXd& ox, double reach) {
  if (!(reach > 0) || !std::isfinite(reach)) throw Error("obstacle proximity: reach must be positive and finite");
  if (ox.rows() != surface.vertex_count())
    throw Error("obstacle proximity: the surface has " + std::to_string(surface.vertex_count()) +
                " vertices, the positions " + std::to_string(ox.rows()));
  cloth.update(x, x, 0.5 * reach);  // boxes of primitives closer than `reach` overlap
  obstacle.update(ox, ox, 0.5 * reach);
  const CandidatePairs c = candidate_pairs(cloth, obstacle);
  const auto& cf = cloth.faces();
  const auto& of = obstacle.faces();

  // The candidates' closest points in parallel (each kept pair in its chunk's buffer, in
  // candidate order), then the nearest per cloth primitive serially in that order.
  const std::vector<ProximityPair> vertex_pairs = core::parallel_collect<ProximityPair>(
      c.vertex_face.size(),
      [&](std::size_t k, std::vector<ProximityPair>& kept) {
        const auto& [v, f] = c.vertex_face[k];  // cloth vertex, obstacle face
        const int a = of(f, 0), b = of(f, 1), d = of(f, 2);
        ProximityPair p = vertex_face_proximity(at(x, v), at(ox, a), at(ox, b), at(ox, d));
        if (p.distance >= reach) return;
        // The nearest obstacle point may lie inside the face, on an edge or at a corner: the outward
        // normal of that feature says where outside is. Outside it, the direction from the obstacle
        // point to the cloth vertex is the exact contact normal (it lies in the feature's normal cone).
        const int corners[3] = {a, b, d};
        int on[3], count = 0;
        for (int j = 0; j < 3; ++j)
          if (p.weights[j + 1] != 0) on[count++] = corners[j];
        const Vector3d outside = count == 3 ? surface.face_normal(f)
                                 : count == 2 ? surface.edge_normal(on[0], on[1])
                                              : surface.vertex_normal(on[0]);
        if (outside.squaredNorm() == 0) return;  // a degenerate obstacle feature has no outside
        const Vector3d separation = at(x, v) + p.weights[1] * at(ox, a) + p.weights[2] * at(ox, b) + p.weights[3] * at(ox, d);
        p.normal = count < 3 && p.distance > 0 && separation.dot(outside) > 0 ? Vector3d(separation / p.distance) : outside;
        p.first = v, p.second = f, p.vertices = {v, a, b, d};
        kept.push_back(p);
      },
      kPairChunk);
  const std::vector<ProximityPair> face_pairs = core::parallel_collect<ProximityPair>(
      c.face_vertex.size(),
      [&](std::size_t k, std::vector<ProximityPair>& kept) {
        const auto& [f, q] = c.face_vertex[k];  // cloth face, obstacle vertex
        const int a = cf(f, 0), b = cf(f, 1), d = cf(f, 2);
        ProximityPair p = vertex_face_proximity(at(ox, q), at(x, a), at(x, b), at(x, d));
        if (!p.interior || p.distance >= reach) return;
        // Along the obstacle's outward vertex normal, not the cloth face's: a cloth face tilted
        // against the obstacle surface (a wrinkle in contact) would otherwise push along its own
        // normal, and that penalty's stiffness, far above the cloth's inertia in the implicit solve,
        // would resist the cloth sliding over the obstacle. Σ w x = obstacle vertex - cloth point, so
        // n = -(outward normal) makes the separation positive outside.
        const Vector3d& outside = surface.vertex_normal(q);
        if (outside.squaredNorm() == 0) return;
        p.normal = -outside;
        p.first = q, p.second = f, p.vertices = {q, a, b, d};
        kept.push_back(p);
      },
      kPairChunk);
  const std::vector<ProximityPair> edge_pairs = core::parallel_collect<ProximityPair>(
      c.edge_edge.size(),
      [&](std::size_t k, std::vector<ProximityPair>& kept) {
        const auto& [e, g] = c.edge_edge[k];  // cloth edge, obstacle edge
        const auto& ea = cloth.edges()[e];
        const auto& eb = obstacle.edges()[g];
        ProximityPair p = edge_edge_proximity(at(x, ea[0]), at(x, ea[1]), at(ox, eb[0]), at(ox, eb[1]));
        if (!p.interior || p.distance >= reach) return;
        p.normal = surface.edge_normal(eb[0], eb[1]);
        if (p.normal.squaredNorm() == 0) return;
        p.first = e, p.second = g, p.vertices = {ea[0], ea[1], eb[0], eb[1]};
        kept.push_back(p);
      },
      kPairChunk);
  Nearest by_vertex(cloth.vertex_count()), by_face(cf.rows()), by_edge(cloth.edges().size());
  for (const ProximityPair& p : vertex_pairs) by_vertex.offer(p.first, p);
  for (const ProximityPair& p : face_pairs) by_face.offer(p.second, p);
  for (const ProximityPair& p : edge_pairs) by_edge.offer(p.first, p);
  ProximityBetween out;
  out.a_vertex_b_face = by_vertex.collect();
  out.b_vertex_a_face = by_face.collect();
  out.edge_edge = by_edge.collect();
  return out;
}

}  // namespace loom::physics::collision
