// Quality metrics in material, world and metric space (METHOD.md §8).
#include "loom/remesh/quality.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "loom/core/cloth_mesh.hpp"

namespace loom::remesh {

using core::Mesh;

void triangle_quality(const std::array<double, 3>& l2, double area, double& min_angle, double& aspect) {
  std::array<double, 3> l{std::sqrt(l2[0]), std::sqrt(l2[1]), std::sqrt(l2[2])};
  min_angle = 180;
  for (int k = 0; k < 3; ++k) {
    // Angle opposite side k, law of cosines.
    double b = l[(k + 1) % 3], c = l[(k + 2) % 3];
    double cosang = (b * b + c * c - l2[k]) / (2 * b * c);
    double ang = (b > 0 && c > 0) ? std::acos(std::clamp(cosang, -1.0, 1.0)) * 180 / M_PI : 0.0;
    min_angle = std::min(min_angle, ang);
  }
  double P = l[0] + l[1] + l[2];
  aspect = P > 0 ? 12 * std::sqrt(3.0) * area / (P * P) : 0.0;  // METHOD.md §8, 12√3A/P²
}

namespace {

core::json to_json(const Percentiles& p) { return {{"min", p.min}, {"p1", p.p1}, {"p5", p.p5}, {"p50", p.p50}}; }
core::json to_json(const SpaceQuality& q) {
  return {{"min_angle_deg", to_json(q.min_angle_deg)}, {"aspect", to_json(q.aspect)}};
}

// Squared metric side lengths (side k opposite vertex k) and metric area of face f, in the mean
// of its vertices' tensors.
void face_metric(const core::ClothMesh& cm, core::FaceId f, std::array<double, 3>& l2, double& area) {
  const auto vs = cm.face_vertices(f);
  Eigen::Vector2d u[3];
  Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
  for (int k = 0; k < 3; ++k) {
    u[k] = {cm.u(vs[k]).x(), cm.u(vs[k]).y()};
    M += cm.sizing(vs[k]) / 3;
  }
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d du = u[(k + 2) % 3] - u[(k + 1) % 3];
    l2[k] = std::max(0.0, du.dot(M * du));
  }
  const double Au = 0.5 * ((u[1] - u[0]).x() * (u[2] - u[0]).y() - (u[2] - u[0]).x() * (u[1] - u[0]).y());
  area = std::sqrt(std::max(0.0, M.determinant())) * Au;
}

}  // namespace

std::vector<double> metric_min_angles_deg(const core::ClothMesh& cm) {
  std::vector<double> out;
  for (core::FaceId f : cm.mesh().faces()) {
    std::array<double, 3> l2;
    double area, angle, aspect;
    face_metric(cm, f, l2, area);
    triangle_quality(l2, area, angle, aspect);
    out.push_back(angle);
  }
  return out;
}

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(std::floor(q * (v.size() - 1)))]; };
  p.min = v.front();
  p.p1 = at(0.01);
  p.p5 = at(0.05);
  p.p50 = at(0.5);
  return p;
}

QualityReport measure_quality(const core::ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  QualityReport q;
  q.triangles = m.number_of_faces();
  q.edges = m.number_of_edges();
  q.vertices = m.number_of_vertices();
  std::vector<double> angle[3], aspect[3];
  // Triangles per vertex: a boundary vertex with one triangle has its angle forced.
  std::vector<int> incident(m.num_vertices(), 0);
  for (core::FaceId f : m.faces())
    for (core::VertexId v : cm.face_vertices(f)) ++incident[v.idx()];
  q.metric_min_angle_unforced_deg = 180;
  for (core::FaceId f : m.faces()) {
    auto vs = cm.face_vertices(f);
    Eigen::Vector2d u[3];
    Eigen::Vector3d x[3];
    for (int k = 0; k < 3; ++k) {
      u[k] = {cm.u(vs[k]).x(), cm.u(vs[k]).y()};
      x[k] = {cm.x(vs[k]).x(), cm.x(vs[k]).y(), cm.x(vs[k]).z()};
    }
    std::array<double, 3> lu, lx, lm;
    for (int k = 0; k < 3; ++k) {  // side k is opposite vertex k
      Eigen::Vector2d du = u[(k + 2) % 3] - u[(k + 1) % 3];
      lu[k] = du.squaredNorm();
      lx[k] = (x[(k + 2) % 3] - x[(k + 1) % 3]).squaredNorm();
    }
    double Au = 0.5 * ((u[1] - u[0]).x() * (u[2] - u[0]).y() - (u[2] - u[0]).x() * (u[1] - u[0]).y());
    double Ax = 0.5 * (x[1] - x[0]).cross(x[2] - x[0]).norm();
    double Am;
    face_metric(cm, f, lm, Am);
    for (int k = 0; k < 3; ++k) {  // the metric angle at vertex k, opposite side k
      if (incident[vs[k].idx()] == 1) continue;
      const double b2 = lm[(k + 1) % 3], c2 = lm[(k + 2) % 3];
      const double bc = std::sqrt(b2 * c2);
      const double ang = bc > 0 ? std::acos(std::clamp((b2 + c2 - lm[k]) / (2 * bc), -1.0, 1.0)) * 180 / M_PI : 0.0;
      q.metric_min_angle_unforced_deg = std::min(q.metric_min_angle_unforced_deg, ang);
    }
    const std::array<double, 3>* l2[3] = {&lu, &lx, &lm};
    const double areas[3] = {Au, Ax, Am};
    for (int s = 0; s < 3; ++s) {
      double a, r;
      triangle_quality(*l2[s], areas[s], a, r);
      angle[s].push_back(a);
      aspect[s].push_back(r);
    }
  }
  SpaceQuality* spaces[3] = {&q.material, &q.world, &q.metric};
  for (int s = 0; s < 3; ++s) {
    spaces[s]->min_angle_deg = percentiles(angle[s]);
    spaces[s]->aspect = percentiles(aspect[s]);
  }
  std::vector<double> sizes;
  std::size_t le1 = 0, half = 0, root2 = 0;
  for (core::EdgeId e : m.edges()) {
    core::VertexId a = m.vertex(e, 0), b = m.vertex(e, 1);
    Eigen::Vector2d d(cm.u(a).x() - cm.u(b).x(), cm.u(a).y() - cm.u(b).y());
    double s = std::sqrt(std::max(0.0, d.dot(0.5 * (cm.sizing(a) + cm.sizing(b)) * d)));  // §2 edge size
    sizes.push_back(s);
    le1 += s <= 1;
    half += s >= 0.5 && s <= 1;
    root2 += s >= std::sqrt(0.5) && s <= std::sqrt(2.0);
  }
  const double ne = std::max<std::size_t>(1, sizes.size());
  q.edge_size.share_le_1 = le1 / ne;
  q.edge_size.share_in_half_one = half / ne;
  q.edge_size.share_in_sqrt2 = root2 / ne;
  q.edge_size.max = sizes.empty() ? 0 : *std::max_element(sizes.begin(), sizes.end());
  q.edge_size.size = percentiles(sizes);
  return q;
}

core::json quality_to_json(const QualityReport& q) {
  core::json j;
  j["triangles"] = q.triangles;
  j["edges"] = q.edges;
  j["vertices"] = q.vertices;
  j["material"] = to_json(q.material);
  j["world"] = to_json(q.world);
  j["metric"] = to_json(q.metric);
  j["metric"]["min_angle_deg"]["min_unforced"] = q.metric_min_angle_unforced_deg;
  j["metric"]["edge_size"] = {{"share_le_1", q.edge_size.share_le_1},
                              {"share_in_half_one", q.edge_size.share_in_half_one},
                              {"share_in_sqrt2", q.edge_size.share_in_sqrt2},
                              {"max", q.edge_size.max},
                              {"percentiles", to_json(q.edge_size.size)}};
  return j;
}

}  // namespace loom::remesh
