// Data-driven stretching kernel (ARCSIM_FORMAT.md §8.3).
#include "loom/physics/energies/data_stretching.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "loom/physics/energies/stretching.hpp"
#include "loom/physics/psd.hpp"

namespace loom::physics::data_stretching {

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// The triangle's strain and the derivatives of G in the 6 coordinates (f0, f1) of F.
struct Kinematics {
  Eigen::Vector3d f0, f1;        // columns of F
  Eigen::Vector3d G;             // (G00, G11, G01)
  Eigen::Matrix<double, 3, 6> J; // ∂G/∂(f0, f1): rows [f0ᵀ 0], [0 f1ᵀ], [f1ᵀ/2 f0ᵀ/2]
  Eigen::Matrix<double, 3, 2> D; // Δ β: F = X D, ∂F/∂x_j = D_{j·}
};

Kinematics kinematics(const Vec9& x, const Eigen::Matrix2d& beta) {
  Kinematics k;
  const Eigen::Matrix<double, 3, 2> F = stretching::deformation_gradient(x, beta);
  k.f0 = F.col(0);
  k.f1 = F.col(1);
  k.G << 0.5 * (k.f0.squaredNorm() - 1.0), 0.5 * (k.f1.squaredNorm() - 1.0), 0.5 * k.f0.dot(k.f1);
  k.J.setZero();
  k.J.block<1, 3>(0, 0) = k.f0.transpose();
  k.J.block<1, 3>(1, 3) = k.f1.transpose();
  k.J.block<1, 3>(2, 0) = 0.5 * k.f1.transpose();
  k.J.block<1, 3>(2, 3) = 0.5 * k.f0.transpose();
  k.D = stretching::incidence_times_beta(beta);
  return k;
}

// q(G) with E = (A/2) K·q: (G00², 2 G00 G11, G11², 2 G01²), and ∂q/∂G (4x3).
Eigen::Vector4d quadratic_terms(const Eigen::Vector3d& G) {
  return {G[0] * G[0], 2 * G[0] * G[1], G[1] * G[1], 2 * G[2] * G[2]};
}
Eigen::Matrix<double, 4, 3> quadratic_terms_derivative(const Eigen::Vector3d& G) {
  Eigen::Matrix<double, 4, 3> dq;
  dq << 2 * G[0], 0, 0,  //
      2 * G[1], 2 * G[0], 0,  //
      0, 2 * G[1], 0,  //
      0, 0, 4 * G[2];
  return dq;
}

// The second-derivative terms Σ_a w_a ∇²_F G_a of a 6x6 Hessian in F: ∇²G00 = diag(I, 0),
// ∇²G11 = diag(0, I), ∇²G01 = [[0, I], [I, 0]]/2.
void add_strain_curvature(Mat6& H, double w00, double w11, double w01) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  H.block<3, 3>(0, 0) += w00 * I;
  H.block<3, 3>(3, 3) += w11 * I;
  H.block<3, 3>(0, 3) += 0.5 * w01 * I;
  H.block<3, 3>(3, 0) += 0.5 * w01 * I;
}

Vec9 to_vertices(const Vec6& gF, const Eigen::Matrix<double, 3, 2>& D) {
  Vec9 g;
  for (int j = 0; j < 3; ++j) g.segment<3>(3 * j) = D(j, 0) * gF.head<3>() + D(j, 1) * gF.tail<3>();
  return g;
}

Mat9 to_vertices(const Mat6& HF, const Eigen::Matrix<double, 3, 2>& D) { return stretching::hessian_to_vertices(HF, D); }

// ∂E/∂G with dK/dG: (A/2) [dKᵀ q + dqᵀ K].
Eigen::Vector3d energy_gradient_in_strain(const Eigen::Vector3d& G, const StretchStiffness& s, double area) {
  return 0.5 * area * (s.dK.transpose() * quadratic_terms(G) + quadratic_terms_derivative(G).transpose() * s.K);
}
}  // namespace

Eigen::Vector3d green_strain(const Vec9& x, const Eigen::Matrix2d& beta) { return kinematics(x, beta).G; }

double energy(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m) {
  const Eigen::Vector3d G = green_strain(x, beta);
  const Eigen::Vector4d K = m.stretching_stiffness(G[0], G[1], G[2]).K;
  // §8.3: E = (A/2) [k0 G00² + 2 k1 G00 G11 + k2 G11² + 2 k3 G01²]
  return 0.5 * area * K.dot(quadratic_terms(G));
}

Vec9 gradient(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m) {
  const Kinematics k = kinematics(x, beta);
  const StretchStiffness s = m.stretching_stiffness(k.G[0], k.G[1], k.G[2]);
  return to_vertices(Vec6(k.J.transpose() * energy_gradient_in_strain(k.G, s, area)), k.D);
}

Mat9 hessian(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m, bool project) {
  const Kinematics k = kinematics(x, beta);
  const StretchStiffness s = m.stretching_stiffness(k.G[0], k.G[1], k.G[2]);
  const Eigen::Vector4d q = quadratic_terms(k.G);
  const Eigen::Matrix<double, 4, 3> dq = quadratic_terms_derivative(k.G);
  // ∂²E/∂G² = (A/2) [Σ_i q_i ∇²K_i + dKᵀ dq + dqᵀ dK + Σ_i K_i ∇²q_i]
  Eigen::Matrix3d HG = s.dK.transpose() * dq;
  HG += HG.transpose().eval();
  const Eigen::Vector3d mixed = s.d2K.transpose() * q;  // (G00,G11), (G00,G01), (G11,G01)
  HG(0, 1) += mixed[0], HG(1, 0) += mixed[0];
  HG(0, 2) += mixed[1], HG(2, 0) += mixed[1];
  HG(1, 2) += mixed[2], HG(2, 1) += mixed[2];
  HG(0, 0) += 2 * s.K[0];
  HG(0, 1) += 2 * s.K[1], HG(1, 0) += 2 * s.K[1];
  HG(1, 1) += 2 * s.K[2];
  HG(2, 2) += 4 * s.K[3];
  HG *= 0.5 * area;
  const Eigen::Vector3d gG = energy_gradient_in_strain(k.G, s, area);
  // chain rule through G(F): Jᵀ HG J + Σ_a (∂E/∂G_a) ∇²G_a
  Mat6 HF = k.J.transpose() * HG * k.J;
  add_strain_curvature(HF, gG[0], gG[1], gG[2]);
  if (project) HF = project_psd<6>(HF);
  return to_vertices(HF, k.D);
}

Vec9 frozen_gradient(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m) {
  const Eigen::Vector3d G = green_strain(x, beta);
  const Eigen::Vector4d K = m.stretching_stiffness(G[0], G[1], G[2]).K;
  // the orthotropic kernel with its k3 = 2 K3 is the energy with K held constant
  return stretching::gradient(x, beta, area, stretching::Stiffness{K[0], K[1], K[2], 2 * K[3]});
}

Mat9 frozen_hessian(const Vec9& x, const Eigen::Matrix2d& beta, double area, const DataMaterial& m, bool project) {
  const Kinematics k = kinematics(x, beta);
  const Eigen::Vector4d K = m.stretching_stiffness(k.G[0], k.G[1], k.G[2]).K;
  const Eigen::Matrix<double, 1, 6> J0 = k.J.row(0), J1 = k.J.row(1), J2 = k.J.row(2);
  const double G00p = std::max(k.G[0], 0.0), G11p = std::max(k.G[1], 0.0);  // §8.3, G⁺ = max(G, 0)
  // §8.3: H = k0 (∇G00⊗∇G00 + G00⁺ Huu) + k2 (∇G11⊗∇G11 + G11⁺ Hvv)
  //         + k1 (∇G00⊗∇G11 + ∇G11⊗∇G00 + G00⁺ Hvv + G11⁺ Huu) + 2 k3 ∇G01⊗∇G01, times A
  Mat6 HF = K[0] * J0.transpose() * J0 + K[2] * J1.transpose() * J1 +
            K[1] * (J0.transpose() * J1 + J1.transpose() * J0) + 2 * K[3] * J2.transpose() * J2;
  add_strain_curvature(HF, K[0] * G00p + K[1] * G11p, K[2] * G11p + K[1] * G00p, 0.0);
  HF *= area;
  if (project) HF = project_psd<6>(HF);
  return to_vertices(HF, k.D);
}

}  // namespace loom::physics::data_stretching
