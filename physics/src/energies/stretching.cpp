// Orthotropic StVK stretching kernel (METHOD.md §4, stretching).
#include "loom/physics/energies/stretching.hpp"

#include <Eigen/Dense>

#include "loom/physics/psd.hpp"

namespace loom::physics::stretching {

// D = Δ β (3x2): F = X D, so ∂F/∂x_j = D_{j·} (Δ the 3x2 incidence matrix [[-1,-1],[1,0],[0,1]]).
Eigen::Matrix<double, 3, 2> incidence_times_beta(const Eigen::Matrix2d& beta) {
  Eigen::Matrix<double, 3, 2> D;
  D.row(1) = beta.row(0);
  D.row(2) = beta.row(1);
  D.row(0) = -beta.row(0) - beta.row(1);
  return D;
}

namespace {

struct Strain {
  Eigen::Vector3d f0, f1;  // columns of F
  double E00, E11, E01;    // Green strain
};

Strain green_strain(const Vec9& x, const Eigen::Matrix2d& beta) {
  Eigen::Matrix<double, 3, 2> F = deformation_gradient(x, beta);
  Strain s;
  s.f0 = F.col(0);
  s.f1 = F.col(1);
  s.E00 = 0.5 * (s.f0.squaredNorm() - 1.0);
  s.E11 = 0.5 * (s.f1.squaredNorm() - 1.0);
  s.E01 = 0.5 * s.f0.dot(s.f1);
  return s;
}
}  // namespace

bool rest_data(const Eigen::Vector2d& u0, const Eigen::Vector2d& u1, const Eigen::Vector2d& u2,
               Eigen::Matrix2d& beta, double& area) {
  Eigen::Matrix2d Dm;
  Dm.col(0) = u1 - u0;
  Dm.col(1) = u2 - u0;
  double det = Dm.determinant();
  if (!(det > 0)) return false;
  beta = Dm.inverse();
  area = 0.5 * det;  // METHOD.md §1, A = det(Dm)/2
  return true;
}

Eigen::Matrix<double, 3, 2> deformation_gradient(const Vec9& x, const Eigen::Matrix2d& beta) {
  Eigen::Matrix<double, 3, 2> Ds;
  Ds.col(0) = x.segment<3>(3) - x.segment<3>(0);
  Ds.col(1) = x.segment<3>(6) - x.segment<3>(0);
  return Ds * beta;  // METHOD.md §1, F = X Δ β
}

double energy(const Vec9& x, const Eigen::Matrix2d& beta, double area, const Stiffness& k) {
  Strain s = green_strain(x, beta);
  // METHOD.md §4: W = A [k0 E00² + 2 k1 E00 E11 + k2 E11² + k3 E01²] / 2
  return 0.5 * area *
         (k.k0 * s.E00 * s.E00 + 2 * k.k1 * s.E00 * s.E11 + k.k2 * s.E11 * s.E11 + k.k3 * s.E01 * s.E01);
}

Vec9 gradient(const Vec9& x, const Eigen::Matrix2d& beta, double area, const Stiffness& k) {
  Strain s = green_strain(x, beta);
  // ∂W/∂f0, ∂W/∂f1 (f_c the columns of F)
  Eigen::Vector3d g0 = area * ((k.k0 * s.E00 + k.k1 * s.E11) * s.f0 + 0.5 * k.k3 * s.E01 * s.f1);
  Eigen::Vector3d g1 = area * ((k.k1 * s.E00 + k.k2 * s.E11) * s.f1 + 0.5 * k.k3 * s.E01 * s.f0);
  Eigen::Matrix<double, 3, 2> D = incidence_times_beta(beta);
  Vec9 g;
  for (int j = 0; j < 3; ++j) g.segment<3>(3 * j) = D(j, 0) * g0 + D(j, 1) * g1;
  return g;
}

Mat9 hessian(const Vec9& x, const Eigen::Matrix2d& beta, double area, const Stiffness& k,
             bool project) {
  Strain s = green_strain(x, beta);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // 6x6 Hessian in (f0, f1)
  Eigen::Matrix<double, 6, 6> Hf;
  Hf.block<3, 3>(0, 0) = k.k0 * s.f0 * s.f0.transpose() + (k.k0 * s.E00 + k.k1 * s.E11) * I +
                         0.25 * k.k3 * s.f1 * s.f1.transpose();
  Hf.block<3, 3>(3, 3) = k.k2 * s.f1 * s.f1.transpose() + (k.k1 * s.E00 + k.k2 * s.E11) * I +
                         0.25 * k.k3 * s.f0 * s.f0.transpose();
  Hf.block<3, 3>(0, 3) = k.k1 * s.f0 * s.f1.transpose() + 0.25 * k.k3 * s.f1 * s.f0.transpose() +
                         0.5 * k.k3 * s.E01 * I;
  Hf.block<3, 3>(3, 0) = Hf.block<3, 3>(0, 3).transpose();
  Hf *= area;
  if (project) Hf = project_psd<6>(Hf);
  return hessian_to_vertices(Hf, incidence_times_beta(beta));
}

Mat9 hessian_to_vertices(const Eigen::Matrix<double, 6, 6>& HF, const Eigen::Matrix<double, 3, 2>& D) {
  Mat9 H;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
      for (int c = 0; c < 2; ++c)
        for (int d = 0; d < 2; ++d) b += D(i, c) * D(j, d) * HF.block<3, 3>(3 * c, 3 * d);
      H.block<3, 3>(3 * i, 3 * j) = b;
    }
  return H;
}

}  // namespace loom::physics::stretching
