#pragma once
// The 3n x 3n sparse matrix of the implicit step with a fixed sparsity pattern: one 3x3 block
// for every pair of vertices that share a face or a hinge. The pattern (and the map from each
// element's local blocks to value slots) is built once per topology and reused every step;
// `matches` tells when the state's topology changed and the pattern must be rebuilt.
#include <Eigen/Sparse>
#include <array>
#include <vector>

#include "loom/physics/state.hpp"
#include "loom/physics/vertex_corners.hpp"

namespace loom::physics {

class SystemMatrix {
 public:
  // Builds the pattern for the state's faces and hinges (values zero).
  void build_pattern(const State& state);
  bool matches(const State& state) const {
    return built_ && version_ == state.topology_version && n_ == state.num_vertices();
  }
  void set_zero();

  // Adds s * B to the 3x3 block (vertex i, vertex j); (i, j) must be in the pattern.
  // Face f's local vertex pair (a, b) in 0..2 and hinge h's pair in 0..3 use precomputed slots.
  void add_face_block(int f, int a, int b, double s, const Eigen::Matrix3d& B);
  void add_hinge_block(int h, int a, int b, double s, const Eigen::Matrix3d& B);
  void add_diagonal_block(int vertex, double s, const Eigen::Matrix3d& B);

  // Replaces row and column of every DOF of `vertex` by the identity (a prescribed DOF).
  void fix_vertex(int vertex);

  const Eigen::SparseMatrix<double>& matrix() const { return A_; }
  Eigen::SparseMatrix<double>& matrix() { return A_; }
  long pattern_builds() const { return builds_; }
  // Each vertex's face and hinge corners in element order, built with the pattern: the lists by
  // which assembly adds element terms in parallel over vertices (physics/assembly.cpp).
  const VertexCorners& face_corners() const { return face_corners_; }
  const VertexCorners& hinge_corners() const { return hinge_corners_; }

 private:
  // slot of the entry (3i, 3j + c) for c = 0..2; rows 3i..3i+2 follow it contiguously
  using BlockSlots = std::array<int, 3>;
  BlockSlots slots(int i, int j) const;
  void add_block(const BlockSlots& s, double scale, const Eigen::Matrix3d& B);

  Eigen::SparseMatrix<double> A_;                    // 3n x 3n, column-major
  std::vector<std::array<BlockSlots, 9>> face_slots_;     // m x (3x3 local pairs)
  std::vector<std::array<BlockSlots, 16>> hinge_slots_;   // h x (4x4 local pairs)
  std::vector<BlockSlots> diag_slots_;                    // n
  VertexCorners face_corners_, hinge_corners_;
  long version_ = -1;
  int n_ = -1;
  bool built_ = false;
  long builds_ = 0;
};

}  // namespace loom::physics
