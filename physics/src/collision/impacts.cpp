// Broad phase + CCD over a step (see impacts.hpp).
#include "loom/physics/collision/impacts.hpp"

#include <algorithm>
#include <tuple>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::physics::collision {

using Eigen::Vector3d;

namespace {

// A vertex of one of the two meshes.
struct Ref {
  const Eigen::MatrixXd* x0;
  const Eigen::MatrixXd* x1;
  int index;
  bool second;
  Vector3d start() const { return x0->row(index).transpose(); }
  Vector3d end() const { return x1->row(index).transpose(); }
  Vector3d at(double t) const { return (1 - t) * start() + t * end(); }
};

Vector3d unit_or(const Vector3d& n, const Vector3d& fallback) {
  const double m = n.norm();
  if (m > 0) return n / m;
  const double f = fallback.norm();
  return f > 0 ? Vector3d(fallback / f) : Vector3d(0, 0, 1);
}

void vertex_face(const Ref (&r)[4], const CcdParams& params, std::vector<Impact>& out) {
  const CcdResult c = vertex_face_ccd(r[0].start(), r[1].start(), r[2].start(), r[3].start(), r[0].end(), r[1].end(),
                                      r[2].end(), r[3].end(), params);
  if (!c.hit) return;
  Impact i;
  i.kind = Impact::Kind::VertexFace;
  for (int k = 0; k < 4; ++k) i.vertices[k] = r[k].index, i.second_mesh[k] = r[k].second;
  i.toi = c.toi;
  i.weights = {1, -(1 - c.u - c.v), -c.u, -c.v};
  const Vector3d p = r[0].at(c.toi), a = r[1].at(c.toi), b = r[2].at(c.toi), d = r[3].at(c.toi);
  i.normal = unit_or((b - a).cross(d - a), p - ((1 - c.u - c.v) * a + c.u * b + c.v * d));
  i.capped = c.capped;
  out.push_back(i);
}

void edge_edge(const Ref (&r)[4], const CcdParams& params, std::vector<Impact>& out) {
  const CcdResult c = edge_edge_ccd(r[0].start(), r[1].start(), r[2].start(), r[3].start(), r[0].end(), r[1].end(),
                                    r[2].end(), r[3].end(), params);
  if (!c.hit) return;
  Impact i;
  i.kind = Impact::Kind::EdgeEdge;
  for (int k = 0; k < 4; ++k) i.vertices[k] = r[k].index, i.second_mesh[k] = r[k].second;
  i.toi = c.toi;
  i.weights = {1 - c.u, c.u, -(1 - c.v), -c.v};
  const Vector3d a0 = r[0].at(c.toi), a1 = r[1].at(c.toi), b0 = r[2].at(c.toi), b1 = r[3].at(c.toi);
  i.normal = unit_or((a1 - a0).cross(b1 - b0), ((1 - c.u) * a0 + c.u * a1) - ((1 - c.v) * b0 + c.v * b1));
  i.capped = c.capped;
  out.push_back(i);
}

// Candidate pairs per chunk of the parallel CCD: one pair's CCD ranges from a few box tests
// to thousands of refined boxes, so chunks are small to balance the threads.
constexpr std::size_t kCcdChunk = 64;

void append(std::vector<Impact>& out, const std::vector<Impact>& more) { out.insert(out.end(), more.begin(), more.end()); }

void sort_impacts(std::vector<Impact>& v) {
  std::sort(v.begin(), v.end(), [](const Impact& a, const Impact& b) {
    return std::tie(a.kind, a.second_mesh, a.vertices) < std::tie(b.kind, b.second_mesh, b.vertices);
  });
}

}  // namespace

std::vector<Impact> self_impacts(SweptMesh& mesh, const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1,
                                 const CcdParams& params, const std::vector<std::uint8_t>* active,
                                 const std::vector<int>* group) {
  mesh.update(x0, x1, 0.0);
  const auto& F = mesh.faces();
  CandidatePairs c;
  if (group) {  // a primitive's vertices all lie in one group: compare one vertex of each
    const std::vector<int>& g = *group;
    if (static_cast<int>(g.size()) != mesh.vertex_count())
      throw Error("self impacts: " + std::to_string(g.size()) + " group entries for " +
                  std::to_string(mesh.vertex_count()) + " vertices");
    c = self_candidate_pairs(
        mesh, [&](int v, int f) { return g[v] != g[F(f, 0)]; },
        [&](int e, int h) { return g[mesh.edges()[e][0]] != g[mesh.edges()[h][0]]; });
  } else {
    c = self_candidate_pairs(mesh);
  }
  auto ref = [&](int v) { return Ref{&x0, &x1, v, false}; };
  auto any_active = [&](int a, int b, int d, int e) {
    return !active || (*active)[a] || (*active)[b] || (*active)[d] || (*active)[e];
  };
  std::vector<Impact> out = core::parallel_collect<Impact>(
      c.vertex_face.size(),
      [&](std::size_t k, std::vector<Impact>& found) {
        const auto& [v, f] = c.vertex_face[k];
        if (any_active(v, F(f, 0), F(f, 1), F(f, 2)))
          vertex_face({ref(v), ref(F(f, 0)), ref(F(f, 1)), ref(F(f, 2))}, params, found);
      },
      kCcdChunk);
  append(out, core::parallel_collect<Impact>(
                  c.edge_edge.size(),
                  [&](std::size_t k, std::vector<Impact>& found) {
                    const auto& [e, g] = c.edge_edge[k];
                    const auto& p = mesh.edges()[e];
                    const auto& q = mesh.edges()[g];
                    if (any_active(p[0], p[1], q[0], q[1]))
                      edge_edge({ref(p[0]), ref(p[1]), ref(q[0]), ref(q[1])}, params, found);
                  },
                  kCcdChunk));
  sort_impacts(out);
  return out;
}

std::vector<Impact> impacts_between(SweptMesh& a, const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1, SweptMesh& b,
                                    const Eigen::MatrixXd& y0, const Eigen::MatrixXd& y1, const CcdParams& params,
                                    const std::vector<std::uint8_t>* active) {
  a.update(x0, x1, 0.0);
  b.update(y0, y1, 0.0);
  const CandidatePairs c = candidate_pairs(a, b);
  auto ra = [&](int v) { return Ref{&x0, &x1, v, false}; };
  auto rb = [&](int v) { return Ref{&y0, &y1, v, true}; };
  const auto& Fa = a.faces();
  const auto& Fb = b.faces();
  auto on = [&](int v) { return !active || (*active)[v]; };
  std::vector<Impact> out = core::parallel_collect<Impact>(
      c.vertex_face.size(),
      [&](std::size_t k, std::vector<Impact>& found) {
        const auto& [v, f] = c.vertex_face[k];
        if (on(v)) vertex_face({ra(v), rb(Fb(f, 0)), rb(Fb(f, 1)), rb(Fb(f, 2))}, params, found);
      },
      kCcdChunk);
  append(out, core::parallel_collect<Impact>(
                  c.face_vertex.size(),
                  [&](std::size_t k, std::vector<Impact>& found) {
                    const auto& [f, v] = c.face_vertex[k];
                    if (on(Fa(f, 0)) || on(Fa(f, 1)) || on(Fa(f, 2)))
                      vertex_face({rb(v), ra(Fa(f, 0)), ra(Fa(f, 1)), ra(Fa(f, 2))}, params, found);
                  },
                  kCcdChunk));
  append(out, core::parallel_collect<Impact>(
                  c.edge_edge.size(),
                  [&](std::size_t k, std::vector<Impact>& found) {
                    const auto& [e, g] = c.edge_edge[k];
                    const auto& p = a.edges()[e];
                    const auto& q = b.edges()[g];
                    if (on(p[0]) || on(p[1])) edge_edge({ra(p[0]), ra(p[1]), rb(q[0]), rb(q[1])}, params, found);
                  },
                  kCcdChunk));
  sort_impacts(out);
  return out;
}

}  // namespace loom::physics::collision
