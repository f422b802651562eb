#pragma once
// Projection of a symmetric matrix onto the positive semi-definite cone by clamping negative
// eigenvalues to zero (the "eigen-clamp" used for every per-element Hessian).
#include <Eigen/Dense>

namespace loom::physics {

template <int N>
Eigen::Matrix<double, N, N> project_psd(const Eigen::Matrix<double, N, N>& H) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(H);
  Eigen::Matrix<double, N, 1> lambda = eig.eigenvalues();
  if (lambda.minCoeff() >= 0) return H;
  lambda = lambda.cwiseMax(0.0);
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace loom::physics
