// The sizing field on a cloth mesh: gathers each face's data and calls the kernels of
// sizing_tensors.hpp (METHOD.md §2).
#include "loom/remesh/sizing_field.hpp"

#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"
#include "loom/remesh/sizing_tensors.hpp"
#include "eigen_points.hpp"

namespace loom::remesh {

using core::FaceId;
using core::HalfedgeId;
using core::Mesh;
using core::VertexId;

namespace {

Eigen::Vector3d face_normal_area(const core::ClothMesh& cm, FaceId f) {  // 2 × world area × n
  auto vs = cm.face_vertices(f);
  return (ev(cm.x(vs[1])) - ev(cm.x(vs[0]))).cross(ev(cm.x(vs[2])) - ev(cm.x(vs[0])));
}

// Signed world dihedral angle across the edge of halfedge h (0 on the boundary).
double dihedral_angle(const core::ClothMesh& cm, HalfedgeId h) {
  const Mesh& m = cm.mesh();
  if (m.is_border(h) || m.is_border(m.opposite(h))) return 0.0;
  Eigen::Vector3d n0 = face_normal_area(cm, m.face(h)), n1 = face_normal_area(cm, m.face(m.opposite(h)));
  if (n0.norm() == 0 || n1.norm() == 0) return 0.0;
  n0.normalize();
  n1.normalize();
  Eigen::Vector3d e = ev(cm.x(m.target(h))) - ev(cm.x(m.source(h)));
  if (e.norm() == 0) return 0.0;
  return std::atan2(n0.cross(n1).dot(e.normalized()), n0.dot(n1));
}

}  // namespace

std::vector<Tensor2> FaceSizingComponents::enabled(const SizingCriteria& c) const {
  std::vector<Tensor2> out;
  if (c.curvature_dihedral) out.push_back(curvature_dihedral);
  if (c.curvature_normals) out.push_back(curvature_normals);
  if (c.compression) out.push_back(compression);
  if (c.velocity) out.push_back(velocity);
  if (c.obstacle) out.push_back(obstacle);
  return out;
}

std::vector<FaceSizingComponents> face_sizing_components(const core::ClothMesh& cm, const SizingParams& p,
                                                         const SizingContext& ctx) {
  const Mesh& m = cm.mesh();
  // Unit vertex normals: area-weighted mean of the incident face normals.
  std::vector<Eigen::Vector3d> vn(m.num_vertices(), Eigen::Vector3d::Zero());
  for (FaceId f : m.faces()) {
    Eigen::Vector3d n = face_normal_area(cm, f);
    for (VertexId v : cm.face_vertices(f)) vn[v.idx()] += n;
  }
  for (auto& n : vn)
    if (n.norm() > 0) n.normalize();

  const double reach = p.obstacle_distance_factor * ctx.repulsion_thickness;
  std::vector<FaceSizingComponents> out(m.num_faces());
  // Pure per-face work, in parallel (core/parallel.hpp): each face reads the mesh and writes only
  // its own slot, so the tensors do not depend on the thread count.
  const std::vector<FaceId> faces(m.faces().begin(), m.faces().end());
  core::parallel_for(faces.size(), [&](std::size_t i) {
    const FaceId f = faces[i];
    auto vs = cm.face_vertices(f);
    MaterialTriangle t;
    std::array<Eigen::Vector3d, 3> x, v, n;
    for (int k = 0; k < 3; ++k) {
      t.u[k] = ev(cm.u(vs[k]));
      x[k] = ev(cm.x(vs[k]));
      v[k] = ev(cm.velocity(vs[k]));
      n[k] = vn[vs[k].idx()];
    }
    FaceSizingComponents& c = out[f.idx()];
    if (!(t.area() > 0)) return;
    Mat32 grad_n = material_gradient(t, n);
    if (p.criteria.curvature_dihedral) {
      // Edge k is opposite vertex k: the halfedge from vs[k+1] to vs[k+2].
      std::array<double, 3> theta{};
      HalfedgeId h = m.halfedge(f);  // target vs[0]; next targets vs[1], then vs[2]
      for (int k = 0; k < 3; ++k) {
        HalfedgeId g = h;
        int steps = 0;  // a triangle has 3 halfedges: the search is bounded by them
        for (; steps < 3 && !(m.source(g) == vs[(k + 1) % 3] && m.target(g) == vs[(k + 2) % 3]); ++steps) g = m.next(g);
        if (steps == 3)
          throw RemeshError("sizing field: face " + std::to_string(f.idx()) +
                            " has no halfedge for its edge " + std::to_string(k) + " (not a triangle)");
        theta[k] = dihedral_angle(cm, g);
      }
      c.curvature_dihedral = curvature_dihedral_tensor(t, theta, p.refine_angle);
    }
    if (p.criteria.curvature_normals) c.curvature_normals = curvature_normals_tensor(t, n, p.refine_angle);
    if (p.criteria.compression)
      c.compression = compression_tensor(material_gradient(t, x), grad_n, p.refine_compression);
    if (p.criteria.velocity) c.velocity = velocity_tensor(material_gradient(t, v), p.refine_velocity);
    if (p.criteria.obstacle && !ctx.obstacles.empty()) {
      Tensor2 sum = Tensor2::Zero();
      for (int k = 0; k < 3; ++k) {
        // Nearest obstacle point over every obstacle within reach of this vertex.
        std::optional<Eigen::Vector3d> best;
        for (const ObstacleQuery* o : ctx.obstacles) {
          auto q = o->nearest_point(x[k], reach);
          if (q && (!best || (x[k] - *q).norm() < (x[k] - *best).norm())) best = q;
        }
        if (!best || (x[k] - *best).norm() == 0) continue;
        Eigen::Vector3d nrm = (x[k] - *best).normalized();
        sum += obstacle_vertex_tensor(t, x, k, *best, nrm);
      }
      c.obstacle = sum / 3;  // METHOD.md §2, obstacle term: (1/3) Σ_v
    }
  });
  return out;
}

void compute_vertex_sizing(core::ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  for (VertexId v : m.vertices()) {
    Tensor2 sum = Tensor2::Zero();
    double area = 0;
    for (HalfedgeId h : CGAL::halfedges_around_target(v, m)) {
      if (m.is_border(h)) continue;
      double a = cm.material_area(m.face(h));
      sum += a * cm.face_sizing(m.face(h));
      area += a;
    }
    cm.sizing(v) = area > 0 ? Tensor2(sum / area) : Tensor2::Zero();  // METHOD.md §2, vertex tensor
  }
  if (cm.has_seams()) seam_sizing_max(cm);
}

void seam_sizing_max(core::ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  // (vertex index, tensor mapped from a partner), in halfedge order
  std::vector<std::pair<std::uint32_t, Tensor2>> mapped;
  auto frame = [](const Eigen::Vector2d& t) {  // columns: the unit direction and its left normal
    Eigen::Matrix2d f;
    f << t.x(), -t.y(), t.y(), t.x();
    return f;
  };
  for (HalfedgeId h : m.halfedges()) {
    if (!cm.seam(h)) continue;
    const HalfedgeId p = cm.seam_partner(h);
    if (p == HalfedgeId()) continue;
    const VertexId a1 = m.source(h), a2 = m.target(h), ps = m.source(p), pt = m.target(p);
    const Eigen::Vector2d ta = ev(cm.u(a2)) - ev(cm.u(a1)), tb = ev(cm.u(ps)) - ev(cm.u(pt));
    if (!(ta.norm() > 0) || !(tb.norm() > 0)) continue;
    // R maps this panel's directions to the partner's: ta -> tb, its left normal -> tb's
    const Eigen::Matrix2d R = frame(tb.normalized()) * frame(ta.normalized()).transpose();
    mapped.emplace_back(a1.idx(), Tensor2(R.transpose() * cm.sizing(pt) * R));
    mapped.emplace_back(a2.idx(), Tensor2(R.transpose() * cm.sizing(ps) * R));
  }
  std::stable_sort(mapped.begin(), mapped.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Tensor2> parts;
  for (std::size_t i = 0; i < mapped.size();) {
    const std::uint32_t v = mapped[i].first;
    parts.assign(1, cm.sizing(VertexId(v)));
    for (; i < mapped.size() && mapped[i].first == v; ++i) parts.push_back(0.5 * (mapped[i].second + mapped[i].second.transpose()));
    cm.sizing(VertexId(v)) = tensor_max(parts);
  }
}

void compute_sizing(core::ClothMesh& cm, const SizingParams& p, const SizingContext& ctx, SizingStats* stats) {
  auto comps = face_sizing_components(cm, p, ctx);
  double shares[6] = {0, 0, 0, 0, 0, 0}, at_min = 0, total = 0;
  for (FaceId f : cm.mesh().faces()) {
    const FaceSizingComponents& c = comps[f.idx()];
    const std::pair<const char*, const Tensor2*> named[] = {{"curvature_dihedral", &c.curvature_dihedral},
                                                             {"curvature_normals", &c.curvature_normals},
                                                             {"compression", &c.compression},
                                                             {"velocity", &c.velocity},
                                                             {"obstacle", &c.obstacle}};
    for (const auto& [name, t] : named)  // NaN or overflow from the cloth's state: a checked error
      if (!t->allFinite())
        throw RemeshError("sizing field: the " + std::string(name) + " tensor of face " + std::to_string(f.idx()) +
                          " is not finite (NaN or overflow in the cloth's positions or velocities)");
    cm.face_sizing(f) = clamp_tensor(combine_tensors(c.enabled(p.criteria), p.combine), p);
    if (!cm.face_sizing(f).allFinite())
      throw RemeshError("sizing field: the combined tensor of face " + std::to_string(f.idx()) + " is not finite");
    if (stats) {
      const double area = cm.material_area(f);
      int dominant = 5;  // none: every criterion is coarser than size_max
      double largest = 1 / (p.size_max * p.size_max);
      for (int k = 0; k < 5; ++k) {
        const double l = eigenvalues(*named[k].second)[1];
        if (l > largest) largest = l, dominant = k;
      }
      shares[dominant] += area;
      // clamp_tensor caps eigenvalues at exactly 1/size_min²: compare with a relative margin
      if (eigenvalues(cm.face_sizing(f))[1] >= (1 - 1e-9) / (p.size_min * p.size_min)) at_min += area;
      total += area;
    }
  }
  if (stats && total > 0) {
    *stats = SizingStats{shares[0] / total, shares[1] / total, shares[2] / total, shares[3] / total,
                         shares[4] / total, shares[5] / total, at_min / total};
  }
  compute_vertex_sizing(cm);
}

}  // namespace loom::remesh
