#pragma once
// For every vertex, the corners of a set of elements (faces: 3 corners, hinges: 4) that lie at
// it, in element order. A sum over elements into per-vertex slots (forces, matrix columns) can
// then run in parallel over vertices: each vertex adds its own corners' terms, in element order,
// which is the order in which one serial loop over the elements would have added them. So the
// sums are bit-identical to the serial loop for any number of threads (physics/assembly.cpp).
#include <Eigen/Core>
#include <vector>

namespace loom::physics {

class VertexCorners {
 public:
  VertexCorners() = default;
  // `elements`: rows of K vertex indices, each in [0, n); a row's corners are 0..K-1. Throws
  // SolverError naming the element when an index is out of range.
  template <int K>
  VertexCorners(const Eigen::Matrix<int, Eigen::Dynamic, K, Eigen::RowMajor>& elements, int n)
      : VertexCorners(elements.data(), static_cast<int>(elements.rows()), K, n) {}
  VertexCorners(const int* elements, int count, int corners_per_element, int n);

  int vertices() const { return static_cast<int>(start_.size()) - 1; }
  int corners_per_element() const { return k_; }
  // Corners at vertex v are the indices [begin(v), end(v)), in increasing element order (and
  // increasing corner order within an element).
  int begin(int v) const { return start_[static_cast<std::size_t>(v)]; }
  int end(int v) const { return start_[static_cast<std::size_t>(v) + 1]; }
  int element(int i) const { return entry_[static_cast<std::size_t>(i)] / k_; }
  int corner(int i) const { return entry_[static_cast<std::size_t>(i)] % k_; }

 private:
  int k_ = 1;
  std::vector<int> start_ = {0};  // vertices + 1 offsets into entry_
  std::vector<int> entry_;        // element * k + corner, grouped by vertex
};

}  // namespace loom::physics
