#pragma once
// Per-face sizing-tensor kernels (METHOD.md §2) and the tensor algebra that combines them.
// Pure Eigen, CGAL-free: the mesh-level driver (sizing_field.hpp) gathers a face's data and
// calls these. Every tensor is a symmetric 2x2 matrix in material space, units m^-2.
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <vector>

#include "loom/remesh/params.hpp"

namespace loom::remesh {

using Tensor2 = Eigen::Matrix2d;
using Mat32 = Eigen::Matrix<double, 3, 2>;

// The material triangle of a face: its three material coordinates (counter-clockwise, m).
struct MaterialTriangle {
  std::array<Eigen::Vector2d, 3> u;
  Eigen::Matrix2d Dm() const;      // [u1-u0, u2-u0]
  double area() const;             // det(Dm)/2 (m^2)
};

// Material gradient of a per-vertex 3-vector q: [q1-q0, q2-q0] Dm^-1 (3x2). METHOD.md §2.
Mat32 material_gradient(const MaterialTriangle& t, const std::array<Eigen::Vector3d, 3>& q);

// Criterion 1(a): S = (1/(2A)) Σ_e θ_e |e| t_e t_eᵀ; returns SᵀS/Δθ². Edge e is opposite
// vertex e (between vertices e+1 and e+2); theta[e] its world dihedral angle (rad, 0 on a
// boundary edge). METHOD.md §2, curvature from dihedral angles.
Tensor2 curvature_dihedral_tensor(const MaterialTriangle& t, const std::array<double, 3>& theta,
                                  double refine_angle);
// Criterion 1(b): (∇n)ᵀ(∇n)/Δθ² from interpolated unit vertex normals n. METHOD.md §2.
Tensor2 curvature_normals_tensor(const MaterialTriangle& t,
                                 const std::array<Eigen::Vector3d, 3>& normals, double refine_angle);
// Criterion 2: pos(-G + sqrt(GᵀG - 4c²P)) / (2c²), G = FᵀF - I, P = adj((∇n)ᵀ∇n).
// F is the 3x2 deformation gradient; grad_n the normal gradient (zero without curvature).
Tensor2 compression_tensor(const Mat32& F, const Mat32& grad_n, double refine_compression);
// Criterion 3: (∇v)ᵀ(∇v)/Δv². METHOD.md §2, velocity term.
Tensor2 velocity_tensor(const Mat32& grad_v, double refine_velocity);
// Criterion 4 for one vertex: with h(x) = n·(x - p) at the three nodes, ∇hᵀ∇h / h(x_v)²
// (the caller averages over the vertices that see an obstacle, METHOD.md §2 obstacle term).
Tensor2 obstacle_vertex_tensor(const MaterialTriangle& t, const std::array<Eigen::Vector3d, 3>& x,
                               int vertex, const Eigen::Vector3d& p, const Eigen::Vector3d& n);

// Disk representation of a symmetric 2x2 tensor [[a,b],[b,d]]: centre ((a-d)/2, b), radius
// (a+d)/2; eigenvalues radius ± |centre|. M ⪰ M_k exactly when disk k lies inside disk M.
struct TensorDisk {
  Eigen::Vector2d centre;
  double radius = 0;
};
TensorDisk to_disk(const Tensor2& M);
Tensor2 from_disk(const TensorDisk& d);

// Tensor maximum: the smallest tensor ⪰ every component in the Loewner order, i.e. the
// smallest disk enclosing the component disks (METHOD.md §2). The enclosing disk is supported
// by at most three component disks (Welzl's basis lemma); components are few (one per
// criterion), so every basis of one, two or three disks is tried and the smallest enclosing
// candidate kept. Returns zero for an empty list. Components must be finite (compute_sizing
// checks them); when rounding leaves no candidate enclosing, a disk that certainly encloses all
// (centred on the first, reaching every other) is returned.
Tensor2 tensor_max(const std::vector<Tensor2>& components);
// Sum of the components (the ablation rule).
Tensor2 tensor_sum(const std::vector<Tensor2>& components);
// Combination by the rule in `p.combine`.
Tensor2 combine_tensors(const std::vector<Tensor2>& components, Combine rule);

// Eigenvalue clamping: λ ← clamp(λ, 1/size_max², 1/size_min²); λ ← max(λ, aspect_min²·λmax).
Tensor2 clamp_tensor(const Tensor2& M, const SizingParams& p);

// Symmetric eigen-decomposition helpers (eigenvalues ascending).
Eigen::Vector2d eigenvalues(const Tensor2& M);
// Applies f to each eigenvalue (of the symmetric part) and rebuilds.
template <class Fn>
Tensor2 map_eigenvalues(const Tensor2& M, Fn f) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(0.5 * (M + M.transpose()));
  Eigen::Vector2d l = es.eigenvalues();
  for (int i = 0; i < 2; ++i) l[i] = f(l[i]);
  return es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace loom::remesh
