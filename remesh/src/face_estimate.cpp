// The triangle count of a remesh, estimated from the size field's metric area before it starts.
#include "loom/remesh/face_estimate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/face_budget.hpp"
#include "loom/core/format.hpp"

namespace loom::remesh {

namespace {

using Vec2 = Eigen::Vector2d;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

std::string point_text(const Vec2& u) { return "(" + num(u.x()) + ", " + num(u.y()) + ")"; }

// Material area of face f, checked: coordinates near 1e300 overflow it to inf.
double checked_area(const core::ClothMesh& cm, core::FaceId f, std::array<Vec2, 3>& u) {
  auto vs = cm.face_vertices(f);
  for (int k = 0; k < 3; ++k) u[k] = Vec2(cm.u(vs[k]).x(), cm.u(vs[k]).y());
  const double area = 0.5 * cross(u[1] - u[0], u[2] - u[0]);
  if (!std::isfinite(area)) {
    double reach = 0;
    for (const Vec2& p : u) reach = std::max(reach, p.cwiseAbs().maxCoeff());
    throw RemeshError("face estimate: the material area of face " + std::to_string(f.idx()) +
                      " is not finite (material coordinates up to " + num(reach) +
                      " overflow it); the mesh's vt or positions are out of range");
  }
  return std::max(area, 0.0);
}

// Adaptive quadrature of the metric density sqrt(det M(u)) over triangles.
class MetricQuadrature {
 public:
  MetricQuadrature(const MetricField& metric, const FaceEstimateOptions& opt)
      : metric_(metric), opt_(opt), left_(opt.max_evaluations) {}

  double face(const std::array<Vec2, 3>& u, double area, std::size_t face_index) {
    face_ = face_index;
    const std::array<double, 3> g = {density(u[0]), density(u[1]), density(u[2])};
    return piece(u, g, area, 0);
  }

 private:
  double density(const Vec2& u) {
    const Tensor2 M = metric_(u);
    const double d = M.determinant();
    if (!M.allFinite() || !std::isfinite(d))
      throw RemeshError("face estimate: the size field is not finite at u = " + point_text(u) + " in face " +
                        std::to_string(face_));
    return std::sqrt(std::max(d, 0.0));  // METHOD.md §2: metric area element sqrt(det M) du
  }

  // ∫ over triangle u (area `area`, corner densities g): accepted when the corner and centroid
  // samples agree, when the piece holds few triangles, or at the depth or evaluation limit
  // (then the sample mean, which overestimates near a peak); split in four otherwise.
  double piece(const std::array<Vec2, 3>& u, const std::array<double, 3>& g, double area, int depth) {
    const double gc = density((u[0] + u[1] + u[2]) / 3);
    const double lo = std::min({g[0], g[1], g[2], gc}), hi = std::max({g[0], g[1], g[2], gc});
    const double mean = area * (g[0] + g[1] + g[2] + gc) / 4;
    if (hi - lo <= opt_.relative_variation * hi || area * hi < opt_.min_faces * remeshed_triangle_metric_area ||
        depth >= opt_.max_depth || left_ <= 0)
      return mean;
    const std::array<Vec2, 3> m = {(u[0] + u[1]) / 2, (u[1] + u[2]) / 2, (u[2] + u[0]) / 2};
    const std::array<double, 3> gm = {density(m[0]), density(m[1]), density(m[2])};
    left_ -= 7;  // 3 midpoints here, 4 centroids in the children
    const double a = area / 4;
    return piece({u[0], m[0], m[2]}, {g[0], gm[0], gm[2]}, a, depth + 1) +
           piece({m[0], u[1], m[1]}, {gm[0], g[1], gm[1]}, a, depth + 1) +
           piece({m[2], m[1], u[2]}, {gm[2], gm[1], g[2]}, a, depth + 1) +
           piece({m[0], m[1], m[2]}, {gm[0], gm[1], gm[2]}, a, depth + 1);
  }

  const MetricField& metric_;
  const FaceEstimateOptions& opt_;
  long left_;
  std::size_t face_ = 0;
};

FaceEstimate finish(double metric_area) {
  if (!std::isfinite(metric_area))
    throw RemeshError("face estimate: the size field's metric area over the mesh overflows (" + num(metric_area) +
                      "); the mesh is far too large for the size field");
  return {metric_area, metric_area / remeshed_triangle_metric_area};
}

}  // namespace

FaceEstimate estimate_faces(const core::ClothMesh& cm, const MetricField& metric, const FaceEstimateOptions& opt) {
  MetricQuadrature q(metric, opt);
  double total = 0;
  std::array<Vec2, 3> u;
  for (core::FaceId f : cm.mesh().faces()) {
    const double area = checked_area(cm, f, u);
    if (area > 0) total += q.face(u, area, f.idx());
  }
  return finish(total);
}

FaceEstimate estimate_faces(const core::ClothMesh& cm) {
  double total = 0;
  std::array<Vec2, 3> u;
  for (core::FaceId f : cm.mesh().faces()) {
    const double area = checked_area(cm, f, u);
    const core::SizingTensor& M = cm.face_sizing(f);
    const double d = M.determinant();
    if (!M.allFinite() || !std::isfinite(d))
      throw RemeshError("face estimate: the sizing tensor of face " + std::to_string(f.idx()) + " is not finite");
    total += area * std::sqrt(std::max(d, 0.0));  // METHOD.md §2: metric area element sqrt(det M) du
  }
  return finish(total);
}

void check_face_budget(const FaceEstimate& e, int max_faces) {
  if (e.faces > max_faces)
    throw RemeshError("remeshing would create " +
                      core::face_budget_exceeded(e.faces, max_faces,
                                                 "loom remesh --max-faces N, or the scene key remesh.max_faces") +
                      "; the size field's metric area over the mesh is " + core::approx_count(e.metric_area));
}

}  // namespace loom::remesh
