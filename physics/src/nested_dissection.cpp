// Geometric nested dissection in material space (elimination order for the sparse Cholesky).
#include "loom/physics/nested_dissection.hpp"

#include <algorithm>
#include <numeric>

namespace loom::physics {

namespace {
struct Dissection {
  const State& s;
  const std::vector<std::vector<int>>& adj;
  int leaf;
  std::vector<int>& order;
  std::vector<std::uint8_t> side;

  void run(std::vector<int> verts) {
    if (static_cast<int>(verts.size()) <= leaf) {
      order.insert(order.end(), verts.begin(), verts.end());
      return;
    }
    Eigen::Vector2d lo = s.u.row(verts[0]).transpose(), hi = lo;
    for (int v : verts) {
      lo = lo.cwiseMin(s.u.row(v).transpose());
      hi = hi.cwiseMax(s.u.row(v).transpose());
    }
    const int ax = (hi - lo).x() >= (hi - lo).y() ? 0 : 1;
    auto less = [&](int a, int b) { return s.u(a, ax) < s.u(b, ax) || (s.u(a, ax) == s.u(b, ax) && a < b); };
    std::vector<int> sorted = verts;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end(), less);
    const int mid = sorted[sorted.size() / 2];
    for (int v : verts) side[v] = less(v, mid) ? 1 : 2;
    std::vector<int> A, B, S;
    for (int v : verts) {
      if (side[v] == 2) {
        B.push_back(v);
        continue;
      }
      bool touches = false;
      for (int w : adj[v]) touches = touches || side[w] == 2;
      (touches ? S : A).push_back(v);
    }
    for (int v : verts) side[v] = 0;
    if (A.empty() || B.empty()) {  // cannot split (all separator): stop here
      order.insert(order.end(), verts.begin(), verts.end());
      return;
    }
    run(std::move(A));
    run(std::move(B));
    order.insert(order.end(), S.begin(), S.end());
  }
};
}  // namespace

std::vector<int> nested_dissection_order(const State& s, int leaf_size) {
  const int n = s.num_vertices();
  std::vector<std::vector<int>> adj(n);
  for (int f = 0; f < s.num_faces(); ++f)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (a != b) adj[s.faces(f, a)].push_back(s.faces(f, b));
  for (int h = 0; h < s.num_hinges(); ++h)
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (a != b) adj[s.hinges(h, a)].push_back(s.hinges(h, b));
  std::vector<int> order;
  order.reserve(n);
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  Dissection d{s, adj, std::max(leaf_size, 1), order, std::vector<std::uint8_t>(n, 0)};
  d.run(std::move(all));
  return order;
}

}  // namespace loom::physics
