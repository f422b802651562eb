// Fixed-pattern block sparse matrix of the implicit step (METHOD.md §4).
#include "loom/physics/system_matrix.hpp"

#include <algorithm>
#include <cassert>

namespace loom::physics {

void SystemMatrix::build_pattern(const State& s) {
  const int n = s.num_vertices();
  // vertex adjacency (sorted, unique) from faces and hinges
  std::vector<std::vector<int>> adj(n);
  for (int i = 0; i < n; ++i) adj[i].push_back(i);
  auto link = [&](const int* v, int k) {
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b)
        if (a != b) adj[v[a]].push_back(v[b]);
  };
  for (int f = 0; f < s.num_faces(); ++f) {
    int v[3] = {s.faces(f, 0), s.faces(f, 1), s.faces(f, 2)};
    link(v, 3);
  }
  for (int h = 0; h < s.num_hinges(); ++h) {
    int v[4] = {s.hinges(h, 0), s.hinges(h, 1), s.hinges(h, 2), s.hinges(h, 3)};
    link(v, 4);
  }
  std::size_t nnz = 0;
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    nnz += 9 * a.size();
  }
  A_.resize(3 * n, 3 * n);
  A_.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = A_.outerIndexPtr();
  int* inner = A_.innerIndexPtr();
  int pos = 0;
  for (int j = 0; j < n; ++j)  // column block j: rows from the (symmetric) adjacency of j
    for (int c = 0; c < 3; ++c) {
      outer[3 * j + c] = pos;
      for (int i : adj[j])
        for (int r = 0; r < 3; ++r) inner[pos++] = 3 * i + r;
    }
  outer[3 * n] = pos;
  A_.makeCompressed();
  std::fill(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), 0.0);

  face_slots_.resize(s.num_faces());
  for (int f = 0; f < s.num_faces(); ++f)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) face_slots_[f][3 * a + b] = slots(s.faces(f, a), s.faces(f, b));
  hinge_slots_.resize(s.num_hinges());
  for (int h = 0; h < s.num_hinges(); ++h)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) hinge_slots_[h][4 * a + b] = slots(s.hinges(h, a), s.hinges(h, b));
  face_corners_ = VertexCorners(s.faces, n);
  hinge_corners_ = VertexCorners(s.hinges, n);
  diag_slots_.resize(n);
  for (int i = 0; i < n; ++i) diag_slots_[i] = slots(i, i);
  version_ = s.topology_version;
  n_ = n;
  built_ = true;
  ++builds_;
}

SystemMatrix::BlockSlots SystemMatrix::slots(int i, int j) const {
  BlockSlots out{};
  for (int c = 0; c < 3; ++c) {
    const int col = 3 * j + c;
    const int* begin = A_.innerIndexPtr() + A_.outerIndexPtr()[col];
    const int* end = A_.innerIndexPtr() + A_.outerIndexPtr()[col + 1];
    const int* it = std::lower_bound(begin, end, 3 * i);
    assert(it != end && *it == 3 * i);
    out[c] = static_cast<int>(it - A_.innerIndexPtr());
  }
  return out;
}

void SystemMatrix::set_zero() { std::fill(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), 0.0); }

void SystemMatrix::add_block(const BlockSlots& sl, double scale, const Eigen::Matrix3d& B) {
  double* val = A_.valuePtr();
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) val[sl[c] + r] += scale * B(r, c);
}

void SystemMatrix::add_face_block(int f, int a, int b, double s, const Eigen::Matrix3d& B) {
  add_block(face_slots_[f][3 * a + b], s, B);
}
void SystemMatrix::add_hinge_block(int h, int a, int b, double s, const Eigen::Matrix3d& B) {
  add_block(hinge_slots_[h][4 * a + b], s, B);
}
void SystemMatrix::add_diagonal_block(int vertex, double s, const Eigen::Matrix3d& B) {
  add_block(diag_slots_[vertex], s, B);
}

void SystemMatrix::fix_vertex(int vertex) {
  // zero the three columns and the three rows (the pattern is symmetric), then unit diagonal
  double* val = A_.valuePtr();
  const int* inner = A_.innerIndexPtr();
  const int* outer = A_.outerIndexPtr();
  for (int c = 0; c < 3; ++c) {
    const int col = 3 * vertex + c;
    for (int p = outer[col]; p < outer[col + 1]; ++p) {
      const int row = inner[p];
      val[p] = 0.0;
      // the symmetric entry (col, row) lives in column `row`
      const int* b = inner + outer[row];
      const int* e = inner + outer[row + 1];
      const int* it = std::lower_bound(b, e, col);
      assert(it != e && *it == col);
      val[it - inner] = 0.0;
    }
  }
  for (int c = 0; c < 3; ++c) A_.coeffRef(3 * vertex + c, 3 * vertex + c) = 1.0;
}

}  // namespace loom::physics
