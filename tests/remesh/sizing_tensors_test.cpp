// Analytic checks of the sizing kernels and the tensor algebra (METHOD.md §2). CGAL-free.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "loom/core/errors.hpp"
#include "loom/remesh/size_spec.hpp"
#include "loom/remesh/sizing_tensors.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::remesh;

namespace {

MaterialTriangle triangle(Eigen::Vector2d a, Eigen::Vector2d b, Eigen::Vector2d c) {
  MaterialTriangle t;
  t.u = {a, b, c};
  return t;
}

Tensor2 random_psd(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(-1, 1);
  Eigen::Matrix2d A;
  A << d(rng), d(rng), d(rng), d(rng);
  return A * A.transpose();
}

// Brute force, independent of tensor_max: bisection on the radius R. A disk of radius R
// centred at C encloses disk k iff |C - c_k| <= R - r_k, so R is feasible iff those disks
// intersect; a non-empty intersection contains its leftmost point, which is the leftmost
// point of one disk or a crossing of two circles, so checking those candidates is exact.
double brute_force_radius(const std::vector<Tensor2>& Ms) {
  std::vector<TensorDisk> ds;
  for (auto& M : Ms) ds.push_back(to_disk(M));
  auto feasible = [&](double R) {
    std::vector<Eigen::Vector2d> cands;
    std::vector<double> rho;
    for (auto& d : ds) {
      if (R < d.radius) return false;
      rho.push_back(R - d.radius);
    }
    for (std::size_t i = 0; i < ds.size(); ++i) {
      cands.push_back(ds[i].centre - Eigen::Vector2d(rho[i], 0));
      for (std::size_t j = i + 1; j < ds.size(); ++j) {
        Eigen::Vector2d dc = ds[j].centre - ds[i].centre;
        double dist = dc.norm();
        if (dist == 0 || dist > rho[i] + rho[j] || dist < std::abs(rho[i] - rho[j])) continue;
        double x = (dist * dist + rho[i] * rho[i] - rho[j] * rho[j]) / (2 * dist);
        double y = std::sqrt(std::max(0.0, rho[i] * rho[i] - x * x));
        Eigen::Vector2d e = dc / dist, n(-e.y(), e.x());
        cands.push_back(ds[i].centre + x * e + y * n);
        cands.push_back(ds[i].centre + x * e - y * n);
      }
    }
    for (auto& C : cands) {
      bool inside = true;
      for (std::size_t k = 0; k < ds.size() && inside; ++k) inside = (C - ds[k].centre).norm() <= rho[k] + 1e-12;
      if (inside) return true;
    }
    return false;
  };
  double lo = 0, hi = 0;
  for (auto& d : ds) {
    lo = std::max(lo, d.radius);
    hi = std::max(hi, (d.centre - ds[0].centre).norm() + d.radius);
  }
  for (int it = 0; it < 200; ++it) {
    double mid = (lo + hi) / 2;
    (feasible(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

TEST(SizingKernels, MaterialGradientOfALinearFieldIsExact) {
  std::uint64_t seed = test::test_seed(3);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-1, 1);
  MaterialTriangle t = triangle({0.1, 0.2}, {0.5, 0.1}, {0.3, 0.6});
  Mat32 A;
  for (int i = 0; i < 6; ++i) A(i / 2, i % 2) = d(rng);
  Eigen::Vector3d b(d(rng), d(rng), d(rng));
  std::array<Eigen::Vector3d, 3> v;
  for (int k = 0; k < 3; ++k) v[k] = A * t.u[k] + b;
  EXPECT_TRUE(material_gradient(t, v).isApprox(A, 1e-12));
  // Velocity criterion: (∇v)ᵀ∇v / Δv².
  const double dv = 0.7;
  Tensor2 M = velocity_tensor(material_gradient(t, v), dv);
  EXPECT_TRUE(M.isApprox(A.transpose() * A / (dv * dv), 1e-12));
  EXPECT_GT(M.norm(), 0);
}

TEST(SizingKernels, UniformCompressionClosedForm) {
  const double c = 0.01;
  for (double s : {0.8, 0.95, 1.0, 1.1}) {
    Mat32 F = Mat32::Zero();
    F(0, 0) = F(1, 1) = s;
    Tensor2 M = compression_tensor(F, Mat32::Zero(), c);
    double expect = std::max(0.0, 1 - s * s) / (c * c);  // max(-G, 0)/c², G = (s² - 1) I
    EXPECT_NEAR(M(0, 0), expect, 1e-9 * (1 + expect)) << "s " << s;
    EXPECT_NEAR(M(1, 1), expect, 1e-9 * (1 + expect)) << "s " << s;
    EXPECT_NEAR(M(0, 1), 0, 1e-9 * (1 + expect));
  }
}

TEST(SizingKernels, AnisotropicCompressionInARotatedFrame) {
  // Compressed by 0.9 along direction a, stretched by 1.1 across, in a rotated frame: only
  // the compressed direction refines, with eigenvalue (1 - 0.81)/c².
  const double c = 0.005, a = 0.4;
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  Eigen::Matrix2d S = R * Eigen::Vector2d(0.9, 1.1).asDiagonal() * R.transpose();
  Mat32 F = Mat32::Zero();
  F.topRows<2>() = S;
  Tensor2 M = compression_tensor(F, Mat32::Zero(), c);
  Eigen::Vector2d dir = R.col(0);
  EXPECT_NEAR(dir.dot(M * dir), (1 - 0.81) / (c * c), 1e-6 / (c * c));
  Eigen::Vector2d across = R.col(1);
  EXPECT_NEAR(across.dot(M * across), 0, 1e-6 / (c * c));
}

TEST(SizingKernels, CurvatureReducesCompressionRefinement) {
  // With curvature, P = adj((∇n)ᵀ∇n) ⪰ 0 lowers the compression tensor (buckles already resolved).
  const double c = 0.01;
  Mat32 F = Mat32::Zero();
  F(0, 0) = F(1, 1) = 0.9;
  Mat32 dn = Mat32::Zero();
  dn(2, 0) = 20;  // normal turning along u_x
  Tensor2 flat = compression_tensor(F, Mat32::Zero(), c), curved = compression_tensor(F, dn, c);
  EXPECT_GT(flat.trace(), 0);
  EXPECT_LT(curved.trace(), flat.trace());
  EXPECT_GE(eigenvalues(curved).minCoeff(), -1e-9);
}

TEST(SizingKernels, DihedralCurvatureOfOneBentEdge) {
  // Right triangle, only edge 0 (hypotenuse, opposite vertex 0) bent by θ: S = θ|e| t tᵀ/(2A).
  MaterialTriangle t = triangle({0, 0}, {1, 0}, {0, 1});
  const double theta = 0.2, dtheta = 0.3;
  Tensor2 M = curvature_dihedral_tensor(t, {theta, 0, 0}, dtheta);
  Eigen::Vector2d n(1 / std::sqrt(2.0), 1 / std::sqrt(2.0));
  Tensor2 S = theta * std::sqrt(2.0) * n * n.transpose() / (2 * 0.5);
  EXPECT_TRUE(M.isApprox(S.transpose() * S / (dtheta * dtheta), 1e-12));
  EXPECT_GT(M.norm(), 0);
}

TEST(TensorMax, DisksAndEigenvalues) {
  Tensor2 M;
  M << 3, 1, 1, 2;
  TensorDisk d = to_disk(M);
  Eigen::Vector2d l = eigenvalues(M);
  EXPECT_NEAR(d.radius - d.centre.norm(), l[0], 1e-12);
  EXPECT_NEAR(d.radius + d.centre.norm(), l[1], 1e-12);
  EXPECT_TRUE(from_disk(d).isApprox(M));
}

TEST(TensorMax, OrthogonalRankOneComponents) {
  Tensor2 a = Eigen::Vector2d(4, 0).asDiagonal(), b = Eigen::Vector2d(0, 9).asDiagonal();
  EXPECT_TRUE(tensor_max({a, b}).isApprox(Tensor2(Eigen::Vector2d(4, 9).asDiagonal()), 1e-12));
  EXPECT_TRUE(tensor_max({a}).isApprox(a));
  EXPECT_TRUE(tensor_max({a, 0.5 * a}).isApprox(a));
  EXPECT_TRUE(tensor_max({}).isZero());
  EXPECT_TRUE(tensor_sum({a, b}).isApprox(a + b));
}

TEST(TensorMax, DominatesEachComponentAndIsTheSmallest) {
  std::uint64_t seed = test::test_seed(42);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> count(2, 5);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Tensor2> Ms(count(rng));
    for (auto& M : Ms) M = random_psd(rng);
    Tensor2 X = tensor_max(Ms);
    for (const auto& M : Ms)
      EXPECT_GE(eigenvalues(X - M).minCoeff(), -1e-9) << "trial " << trial << ": not ⪰ a component";
    double r = to_disk(X).radius, brute = brute_force_radius(Ms);
    EXPECT_NEAR(r, brute, 1e-9 * (1 + brute)) << "trial " << trial << ": not the smallest";
    // The sum also dominates, but is never smaller than the maximum.
    EXPECT_GE(tensor_sum(Ms).trace(), X.trace() - 1e-9);
  }
}

TEST(Clamp, EigenvaluesWithinSizeAndAspectBounds) {
  SizingParams p;  // size_min 0.01, size_max 0.2, aspect_min 0.2
  auto check = [&](const Tensor2& M) {
    Eigen::Vector2d l = eigenvalues(clamp_tensor(M, p));
    EXPECT_GE(l[0], 1 / (p.size_max * p.size_max) * (1 - 1e-12));
    EXPECT_LE(l[1], 1 / (p.size_min * p.size_min) * (1 + 1e-12));
    EXPECT_GE(l[0], p.aspect_min * p.aspect_min * l[1] * (1 - 1e-12));
    return l;
  };
  Eigen::Vector2d l = check(Tensor2::Zero());
  EXPECT_NEAR(l[0], 25, 1e-9);  // 1/size_max²
  l = check(Tensor2(Eigen::Vector2d(1e9, 0).asDiagonal()));
  EXPECT_NEAR(l[1], 1e4, 1e-6);   // 1/size_min²
  EXPECT_NEAR(l[0], 400, 1e-6);   // aspect_min² × 1e4
  l = check(Tensor2(Eigen::Vector2d(100, 50).asDiagonal()));
  EXPECT_NEAR(l[0], 50, 1e-9);    // inside every bound: unchanged
  EXPECT_NEAR(l[1], 100, 1e-9);
}

TEST(SizeSpec, ParsesTheThreeForms) {
  Eigen::Vector2d u(0.3, 0.7);
  EXPECT_TRUE(parse_size_spec("0.1")(u).isApprox(Tensor2::Identity() * 100));
  Tensor2 A = parse_size_spec("0.1,0.5,90")(u);  // 0.1 along u_y, 0.5 along u_x
  EXPECT_NEAR(A(1, 1), 100, 1e-9);
  EXPECT_NEAR(A(0, 0), 4, 1e-9);
  EXPECT_NEAR(A(0, 1), 0, 1e-9);
  auto g = parse_size_spec("graded:0.1,0.3");
  EXPECT_NEAR(g({0, 0})(0, 0), 100, 1e-9);
  EXPECT_NEAR(g({0.5, 0})(0, 0), 25, 1e-9);
  EXPECT_NEAR(g({1, 0.2})(0, 0), 1 / 0.09, 1e-9);
}

TEST(SizeSpec, BadSpecsAreClearErrors) {
  auto message = [](const std::string& spec) {
    try {
      parse_size_spec(spec);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("").find("not a number"), std::string::npos);
  EXPECT_NE(message("abc").find("'abc' is not a number"), std::string::npos);
  EXPECT_NE(message("-0.1").find("positive"), std::string::npos);
  EXPECT_NE(message("0.1,0.2").find("expected 1 value"), std::string::npos);
  EXPECT_NE(message("graded:0.1").find("graded takes"), std::string::npos);
  EXPECT_NE(message("graded:0.1,0.2,1,0").find("x0 < x1"), std::string::npos);
  EXPECT_NE(message("0.1,0,30").find("hy"), std::string::npos);
}
