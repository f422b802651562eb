#pragma once
// Finite-difference helpers and random triangles for the physics tests.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <random>

#include "test_support.hpp"

namespace loom::test {

// Central differences of a scalar function.
template <int N>
Eigen::Matrix<double, N, 1> fd_gradient(const std::function<double(const Eigen::Matrix<double, N, 1>&)>& f,
                                        const Eigen::Matrix<double, N, 1>& x, double h) {
  Eigen::Matrix<double, N, 1> g(x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::Matrix<double, N, 1> a = x, b = x;
    a[i] += h, b[i] -= h;
    g[i] = (f(a) - f(b)) / (2 * h);
  }
  return g;
}

// Central differences of a vector function (column i = ∂g/∂x_i).
template <int N>
Eigen::Matrix<double, N, N> fd_jacobian(
    const std::function<Eigen::Matrix<double, N, 1>(const Eigen::Matrix<double, N, 1>&)>& g,
    const Eigen::Matrix<double, N, 1>& x, double h) {
  Eigen::Matrix<double, N, N> J(x.size(), x.size());
  for (int i = 0; i < x.size(); ++i) {
    Eigen::Matrix<double, N, 1> a = x, b = x;
    a[i] += h, b[i] -= h;
    J.col(i) = (g(a) - g(b)) / (2 * h);
  }
  return J;
}

// |a - b| relative to the larger norm (with a floor so that tiny vectors compare absolutely).
template <class A, class B>
double rel_error(const A& a, const B& b, double floor = 1e-12) {
  return (a - b).norm() / std::max({a.norm(), b.norm(), floor});
}

// A material triangle and a world placement of it, of a named kind.
struct TriangleCase {
  const char* kind;
  Eigen::Vector2d u0, u1, u2;
  Eigen::Matrix<double, 9, 1> x;
};

inline Eigen::Vector3d random_vec(std::mt19937_64& rng, double s) {
  std::uniform_real_distribution<double> d(-s, s);
  return {d(rng), d(rng), d(rng)};
}

// Random, stretched, compressed and nearly degenerate (in world space) triangles, each built on a
// random material triangle with positive area.
inline std::vector<TriangleCase> triangle_cases(std::mt19937_64& rng, int per_kind) {
  std::vector<TriangleCase> out;
  std::uniform_real_distribution<double> U(-1, 1);
  for (int r = 0; r < per_kind; ++r) {
    Eigen::Vector2d u0(U(rng), U(rng)), u1, u2;
    do {
      u1 = u0 + Eigen::Vector2d(0.5 + 0.5 * std::abs(U(rng)), 0.3 * U(rng));
      u2 = u0 + Eigen::Vector2d(0.3 * U(rng), 0.5 + 0.5 * std::abs(U(rng)));
    } while ((u1 - u0).x() * (u2 - u0).y() - (u1 - u0).y() * (u2 - u0).x() < 0.1);
    // a random rotation of the flat triangle into 3-D
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    {
      Eigen::Matrix3d Q = random_matrix<Eigen::Matrix3d>(rng);
      Eigen::HouseholderQR<Eigen::Matrix3d> qr(Q);
      R = qr.householderQ();
    }
    auto place = [&](double sx, double sy, double noise) {
      Eigen::Matrix<double, 9, 1> x;
      const Eigen::Vector2d us[3] = {u0, u1, u2};
      for (int k = 0; k < 3; ++k)
        x.segment<3>(3 * k) = R * Eigen::Vector3d(sx * us[k].x(), sy * us[k].y(), 0) + random_vec(rng, noise);
      return x;
    };
    out.push_back({"random", u0, u1, u2, place(1.0, 1.0, 0.3)});
    out.push_back({"stretched", u0, u1, u2, place(1.4, 1.2, 0.02)});
    out.push_back({"compressed", u0, u1, u2, place(0.7, 0.8, 0.02)});
    // nearly degenerate in world: all three corners close to a line
    Eigen::Matrix<double, 9, 1> x = place(1.0, 1.0, 0.0);
    Eigen::Vector3d dir = (x.segment<3>(3) - x.segment<3>(0)).normalized();
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = x.segment<3>(3 * k) - x.segment<3>(0);
      x.segment<3>(3 * k) = x.segment<3>(0) + dir * p.dot(dir) + 1e-3 * (p - dir * p.dot(dir));
    }
    out.push_back({"near-degenerate", u0, u1, u2, x});
  }
  return out;
}

}  // namespace loom::test
