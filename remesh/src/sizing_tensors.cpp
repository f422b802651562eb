// Per-face sizing kernels and tensor combination (METHOD.md §2). CGAL-free.
#include "loom/remesh/sizing_tensors.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace loom::remesh {

Eigen::Matrix2d MaterialTriangle::Dm() const {
  Eigen::Matrix2d D;
  D.col(0) = u[1] - u[0];
  D.col(1) = u[2] - u[0];
  return D;
}

double MaterialTriangle::area() const { return 0.5 * Dm().determinant(); }

Mat32 material_gradient(const MaterialTriangle& t, const std::array<Eigen::Vector3d, 3>& q) {
  Mat32 dq;
  dq.col(0) = q[1] - q[0];
  dq.col(1) = q[2] - q[0];
  return dq * t.Dm().inverse();  // METHOD.md §2, per-face material gradient
}

Tensor2 curvature_dihedral_tensor(const MaterialTriangle& t, const std::array<double, 3>& theta,
                                  double refine_angle) {
  const double A = t.area();
  assert(A > 0);
  Tensor2 S = Tensor2::Zero();
  for (int e = 0; e < 3; ++e) {
    Eigen::Vector2d edge = t.u[(e + 2) % 3] - t.u[(e + 1) % 3];
    double len = edge.norm();
    if (len == 0) continue;
    Eigen::Vector2d n(edge.y() / len, -edge.x() / len);
    S += theta[e] * len * n * n.transpose();  // METHOD.md §2, 1(a): Σ θ_e |e| t_e t_eᵀ
  }
  S /= 2 * A;
  return S.transpose() * S / (refine_angle * refine_angle);
}

Tensor2 curvature_normals_tensor(const MaterialTriangle& t,
                                 const std::array<Eigen::Vector3d, 3>& normals, double refine_angle) {
  Mat32 dn = material_gradient(t, normals);
  return dn.transpose() * dn / (refine_angle * refine_angle);  // METHOD.md §2, 1(b)
}

Tensor2 compression_tensor(const Mat32& F, const Mat32& grad_n, double c) {
  Tensor2 G = F.transpose() * F - Tensor2::Identity();
  Tensor2 Q = grad_n.transpose() * grad_n;
  Tensor2 P;
  P << Q(1, 1), -Q(0, 1), -Q(1, 0), Q(0, 0);  // adjugate
  Tensor2 root = map_eigenvalues(G.transpose() * G - 4 * c * c * P, [](double l) {
    return std::copysign(std::sqrt(std::abs(l)), l);  // sign-keeping square root
  });
  Tensor2 M = map_eigenvalues(-G + root, [](double l) { return std::max(l, 0.0); });
  return M / (2 * c * c);  // METHOD.md §2, compression term
}

Tensor2 velocity_tensor(const Mat32& grad_v, double refine_velocity) {
  return grad_v.transpose() * grad_v / (refine_velocity * refine_velocity);  // METHOD.md §2, 3
}

Tensor2 obstacle_vertex_tensor(const MaterialTriangle& t, const std::array<Eigen::Vector3d, 3>& x,
                               int vertex, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  Eigen::Vector3d h;
  for (int k = 0; k < 3; ++k) h[k] = n.dot(x[k] - p);
  Eigen::RowVector2d dh = Eigen::RowVector2d(h[1] - h[0], h[2] - h[0]) * t.Dm().inverse();
  double hv = h[vertex];
  if (hv == 0) return Tensor2::Zero();
  return dh.transpose() * dh / (hv * hv);  // METHOD.md §2, obstacle term (one vertex)
}

TensorDisk to_disk(const Tensor2& M) {
  TensorDisk d;
  d.centre = Eigen::Vector2d((M(0, 0) - M(1, 1)) / 2, (M(0, 1) + M(1, 0)) / 2);
  d.radius = (M(0, 0) + M(1, 1)) / 2;
  return d;
}

Tensor2 from_disk(const TensorDisk& d) {
  Tensor2 M;
  M << d.radius + d.centre.x(), d.centre.y(), d.centre.y(), d.radius - d.centre.x();
  return M;
}

namespace {

bool encloses(const TensorDisk& big, const std::vector<TensorDisk>& ds, double tol) {
  for (const auto& d : ds)
    if ((d.centre - big.centre).norm() + d.radius > big.radius + tol) return false;
  return true;
}

// Disks internally tangent to the three given disks (Apollonius, outer solutions).
void tangent_to_three(const TensorDisk& d1, const TensorDisk& d2, const TensorDisk& d3,
                      std::vector<TensorDisk>& out) {
  Eigen::Matrix2d A;
  Eigen::Vector2d b, e;
  const TensorDisk* o[2] = {&d2, &d3};
  for (int k = 0; k < 2; ++k) {
    A.row(k) = 2 * (o[k]->centre - d1.centre).transpose();
    b[k] = o[k]->centre.squaredNorm() - d1.centre.squaredNorm() - o[k]->radius * o[k]->radius +
           d1.radius * d1.radius;
    e[k] = 2 * (o[k]->radius - d1.radius);
  }
  double det = A.determinant();
  double scale = A.cwiseAbs().maxCoeff();
  if (!(std::abs(det) > 1e-14 * scale * scale)) return;
  Eigen::Matrix2d Ai = A.inverse();
  Eigen::Vector2d C0 = Ai * b, C1 = Ai * e;  // C = C0 + C1 R
  Eigen::Vector2d w = C0 - d1.centre;
  double qa = C1.squaredNorm() - 1, qb = 2 * w.dot(C1) + 2 * d1.radius, qc = w.squaredNorm() - d1.radius * d1.radius;
  std::vector<double> roots;
  if (std::abs(qa) < 1e-14) {
    if (qb != 0) roots.push_back(-qc / qb);
  } else {
    double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) return;
    double s = std::sqrt(disc);
    roots.push_back((-qb + s) / (2 * qa));
    roots.push_back((-qb - s) / (2 * qa));
  }
  for (double R : roots)
    if (R >= std::max({d1.radius, d2.radius, d3.radius})) out.push_back({C0 + C1 * R, R});
}

}  // namespace

Tensor2 tensor_max(const std::vector<Tensor2>& components) {
  if (components.empty()) return Tensor2::Zero();
  std::vector<TensorDisk> ds;
  double scale = 0;
  for (const auto& M : components) {
    ds.push_back(to_disk(M));
    scale = std::max(scale, std::abs(ds.back().radius) + ds.back().centre.norm());
  }
  const double tol = 1e-12 * scale;
  const std::size_t n = ds.size();
  TensorDisk best{Eigen::Vector2d::Zero(), std::numeric_limits<double>::infinity()};
  auto consider = [&](const TensorDisk& c) {
    if (c.radius < best.radius && encloses(c, ds, tol)) best = c;
  };
  for (std::size_t i = 0; i < n; ++i) consider(ds[i]);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      Eigen::Vector2d dc = ds[j].centre - ds[i].centre;
      double d = dc.norm();
      if (d == 0) continue;
      double R = (d + ds[i].radius + ds[j].radius) / 2;
      consider({ds[i].centre + (R - ds[i].radius) / d * dc, R});
    }
  std::vector<TensorDisk> cands;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        cands.clear();
        tangent_to_three(ds[i], ds[j], ds[k], cands);
        for (const auto& c : cands) consider(c);
      }
  if (!std::isfinite(best.radius)) {
    // Rounding kept every candidate a hair short of enclosing (components of wildly different
    // magnitude): the disk about the first centre reaching every disk encloses them all.
    best = {ds[0].centre, 0.0};
    for (const TensorDisk& d : ds) best.radius = std::max(best.radius, (d.centre - best.centre).norm() + d.radius);
  }
  return from_disk(best);
}

Tensor2 tensor_sum(const std::vector<Tensor2>& components) {
  Tensor2 S = Tensor2::Zero();
  for (const auto& M : components) S += M;
  return S;
}

Tensor2 combine_tensors(const std::vector<Tensor2>& components, Combine rule) {
  return rule == Combine::Max ? tensor_max(components) : tensor_sum(components);
}

Tensor2 clamp_tensor(const Tensor2& M, const SizingParams& p) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (M + M.transpose()));
  Eigen::Vector2d l = es.eigenvalues();
  const double lo = 1 / (p.size_max * p.size_max), hi = 1 / (p.size_min * p.size_min);
  for (int i = 0; i < 2; ++i) l[i] = std::clamp(l[i], lo, hi);  // METHOD.md §2, clamping
  const double floor = p.aspect_min * p.aspect_min * l.maxCoeff();
  for (int i = 0; i < 2; ++i) l[i] = std::max(l[i], floor);
  return es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
}

Eigen::Vector2d eigenvalues(const Tensor2& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(0.5 * (M + M.transpose()), Eigen::EigenvaluesOnly)
      .eigenvalues();
}

}  // namespace loom::remesh
