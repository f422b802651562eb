// Distances between triangle surfaces: point-triangle distance, a nearest-triangle tree, the
// Hausdorff distance by branch and bound, the mean distance by quadrature.
#include "loom/experiments/analysis/surface_distance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::experiments::analysis {

using V3 = Eigen::Vector3d;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

V3 closest_on_segment(const V3& p, const V3& a, const V3& b) {
  const V3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0)) return a;
  return a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab;
}

double box_distance2(const V3& p, const V3& lo, const V3& hi) {
  return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).squaredNorm();
}

V3 vertex(const TriangleSurface& s, int i) { return s.x.row(i).transpose(); }

std::array<V3, 3> corners(const TriangleSurface& s, int f) {
  return {vertex(s, s.faces(f, 0)), vertex(s, s.faces(f, 1)), vertex(s, s.faces(f, 2))};
}

double bbox_diagonal(const TriangleSurface& a, const TriangleSurface& b) {
  const V3 lo = a.x.colwise().minCoeff().transpose().cwiseMin(b.x.colwise().minCoeff().transpose());
  const V3 hi = a.x.colwise().maxCoeff().transpose().cwiseMax(b.x.colwise().maxCoeff().transpose());
  return (hi - lo).norm();
}

}  // namespace

void check_surface(const TriangleSurface& s) {
  const std::string where = "mesh '" + s.name + "'";
  if (s.x.cols() != 3) throw Error(where + ": positions have " + std::to_string(s.x.cols()) + " columns, expected 3");
  if (s.faces.cols() != 3) throw Error(where + ": faces have " + std::to_string(s.faces.cols()) + " columns, expected 3");
  if (s.x.rows() == 0) throw Error(where + ": no vertices");
  if (s.faces.rows() == 0) throw Error(where + ": no faces");
  for (Eigen::Index i = 0; i < s.x.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(s.x(i, k)))
        throw Error(where + ": vertex " + std::to_string(i) + " has a non-finite coordinate (" + num(s.x(i, k)) + ")");
  for (Eigen::Index f = 0; f < s.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (s.faces(f, k) < 0 || s.faces(f, k) >= s.x.rows())
        throw Error(where + ": face " + std::to_string(f) + " names vertex " + std::to_string(s.faces(f, k)) +
                    " (the mesh has " + std::to_string(s.x.rows()) + " vertices)");
}

V3 closest_point_on_triangle(const V3& p, const V3& a, const V3& b, const V3& c) {
  // Inside: the projection onto the plane lies on the inner side of all three edges. Otherwise
  // the closest point is on the boundary: the nearest of the three edges' closest points.
  const V3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const V3 q = p - n * (n.dot(p - a) / n2);
    if (n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 && n.dot((a - c).cross(q - c)) >= 0)
      return q;
  }
  const std::array<V3, 3> e = {closest_on_segment(p, a, b), closest_on_segment(p, b, c), closest_on_segment(p, c, a)};
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if ((e[k] - p).squaredNorm() < (e[best] - p).squaredNorm()) best = k;
  return e[best];
}

double point_triangle_distance(const V3& p, const V3& a, const V3& b, const V3& c) {
  const V3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const V3 q = p - n * (n.dot(p - a) / n2);
    if (n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 && n.dot((a - c).cross(q - c)) >= 0)
      return std::abs(n.dot(p - a)) / std::sqrt(n2);
  }
  return (closest_point_on_triangle(p, a, b, c) - p).norm();
}

// ---- TriangleTree ----

TriangleTree::TriangleTree(const TriangleSurface& s) : s_(s) {
  check_surface(s);
  const int m = static_cast<int>(s.faces.rows());
  std::vector<V3> centroids(m);
  for (int f = 0; f < m; ++f) {
    const auto c = corners(s, f);
    centroids[f] = (c[0] + c[1] + c[2]) / 3.0;
  }
  face_lo_.resize(m), face_hi_.resize(m);
  for (int f = 0; f < m; ++f) {
    const auto c = corners(s, f);
    face_lo_[f] = c[0].cwiseMin(c[1]).cwiseMin(c[2]), face_hi_[f] = c[0].cwiseMax(c[1]).cwiseMax(c[2]);
  }
  order_.resize(m);
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(2 * (m / leaf_size + 1));
  if (m > 0) build(0, m, centroids);
}

int TriangleTree::build(int begin, int end, const std::vector<V3>& centroids) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  V3 lo = V3::Constant(kInf), hi = V3::Constant(-kInf), clo = lo, chi = hi;
  for (int i = begin; i < end; ++i) {
    for (const V3& c : corners(s_, order_[i])) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
    clo = clo.cwiseMin(centroids[order_[i]]), chi = chi.cwiseMax(centroids[order_[i]]);
  }
  nodes_[id].lo = lo, nodes_[id].hi = hi;
  if (end - begin <= leaf_size) {
    nodes_[id].begin = begin, nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  // A strict total order (ties by face index), so the split is the same on every platform.
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int f, int g) {
    const double cf = centroids[f][axis], cg = centroids[g][axis];
    return cf < cg || (cf == cg && f < g);
  });
  const int left = build(begin, mid, centroids);
  const int right = build(mid, end, centroids);
  nodes_[id].left = left, nodes_[id].right = right;
  return id;
}

double TriangleTree::distance_to_face(const V3& p, int face) const {
  const auto c = corners(s_, face);
  return point_triangle_distance(p, c[0], c[1], c[2]);
}

TriangleTree::Nearest TriangleTree::nearest(const V3& p, double bound, int hint) const {
  Nearest best{kInf, -1};
  if (hint >= 0) {
    best = {distance_to_face(p, hint), hint};
    if (best.distance >= bound) best = {kInf, -1};
  }
  double limit = std::min(bound, best.distance);
  if (nodes_.empty()) return best;
  // Depth first, the nearer child first; a node is skipped when its box is farther than the
  // best distance so far (equal distances are still visited, for the lowest-index tie rule).
  std::vector<std::pair<int, double>> stack{{0, box_distance2(p, nodes_[0].lo, nodes_[0].hi)}};
  while (!stack.empty()) {
    const auto [id, d2] = stack.back();
    stack.pop_back();
    if (d2 > limit * limit) continue;
    const Node& n = nodes_[id];
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int f = order_[i];
        if (box_distance2(p, face_lo_[f], face_hi_[f]) > limit * limit) continue;
        const double d = distance_to_face(p, f);
        if (d < limit || (d == best.distance && f < best.face)) best = {d, f}, limit = std::min(limit, d);
      }
      continue;
    }
    const double dl = box_distance2(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_distance2(p, nodes_[n.right].lo, nodes_[n.right].hi);
    if (dl <= dr) {
      stack.push_back({n.right, dr}), stack.push_back({n.left, dl});
    } else {
      stack.push_back({n.left, dl}), stack.push_back({n.right, dr});
    }
  }
  return best;
}

// ---- Hausdorff by branch and bound ----

namespace {

struct Piece {
  std::array<V3, 3> p;
  std::array<TriangleTree::Nearest, 3> near;
  double lower = 0, upper = 0;
  int face = 0;   // the face of A it lies in
  long seq = 0;   // creation order: ties in the queue go to the older piece
};

struct ByUpper {
  bool operator()(const Piece& x, const Piece& y) const {
    return x.upper < y.upper || (x.upper == y.upper && x.seq > y.seq);
  }
};

// U(T) = min over the corners' nearest triangles t of max_i d(p_i, t); L(T) = max_i d(p_i, B).
void bound_piece(Piece& piece, const TriangleTree& tree) {
  piece.lower = std::max({piece.near[0].distance, piece.near[1].distance, piece.near[2].distance});
  piece.upper = kInf;
  for (int k = 0; k < 3; ++k) {
    const int t = piece.near[k].face;
    bool seen = false;
    for (int j = 0; j < k; ++j) seen |= piece.near[j].face == t;
    if (seen) continue;
    double worst = 0;
    for (int i = 0; i < 3 && worst < piece.upper; ++i)
      worst = std::max(worst, piece.near[i].face == t ? piece.near[i].distance : tree.distance_to_face(piece.p[i], t));
    piece.upper = std::min(piece.upper, worst);
  }
  piece.upper = std::max(piece.upper, piece.lower);
}

}  // namespace

DirectedHausdorff directed_hausdorff(const TriangleSurface& a, const TriangleSurface& b, const DistanceParams& params) {
  check_surface(a);
  check_surface(b);
  const TriangleTree tree(b);
  return directed_hausdorff(a, tree, params);
}

DirectedHausdorff directed_hausdorff(const TriangleSurface& a, const TriangleTree& tree, const DistanceParams& params) {
  check_surface(a);
  DirectedHausdorff r;
  r.tolerance = params.tolerance > 0 ? params.tolerance : params.relative_tolerance * bbox_diagonal(a, tree.surface());
  const double tol = r.tolerance;
  const long cap = params.max_subdivisions > 0
                       ? params.max_subdivisions
                       : std::max(params.min_subdivisions, params.subdivisions_per_face * static_cast<long>(a.faces.rows()));
  // Each vertex of A: its nearest triangle of B (the previous vertex's as hint).
  std::vector<TriangleTree::Nearest> vnear(a.x.rows());
  int hint = -1;
  for (Eigen::Index v = 0; v < a.x.rows(); ++v) hint = (vnear[v] = tree.nearest(vertex(a, v), kInf, hint)).face;
  r.value = -1;
  auto consider = [&](const V3& p, double d, int face) {
    if (d > r.value) r.value = d, r.face = face, r.point = p;
  };
  for (Eigen::Index f = 0; f < a.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) consider(vertex(a, a.faces(f, k)), vnear[a.faces(f, k)].distance, static_cast<int>(f));
  double settled = r.value;  // max of U over the pieces no longer in the queue
  std::priority_queue<Piece, std::vector<Piece>, ByUpper> queue;
  long seq = 0;
  auto offer = [&](Piece&& piece) {
    if (piece.upper <= r.value + tol || piece.upper - piece.lower <= tol)
      settled = std::max(settled, piece.upper);
    else
      queue.push(std::move(piece));
  };
  for (Eigen::Index f = 0; f < a.faces.rows(); ++f) {
    Piece piece;
    piece.p = corners(a, static_cast<int>(f));
    for (int k = 0; k < 3; ++k) piece.near[k] = vnear[a.faces(f, k)];
    piece.face = static_cast<int>(f);
    piece.seq = seq++;
    bound_piece(piece, tree);
    offer(std::move(piece));
  }
  while (!queue.empty()) {
    Piece top = queue.top();
    queue.pop();
    if (top.upper <= r.value + tol) {  // the largest U left: nothing can improve by more than tol
      settled = std::max(settled, top.upper);
      break;
    }
    if (r.subdivisions >= cap) {
      r.capped = true;
      settled = std::max(settled, top.upper);
      break;
    }
    ++r.subdivisions;
    std::array<V3, 3> mid;
    std::array<TriangleTree::Nearest, 3> mnear;
    for (int k = 0; k < 3; ++k) {
      const int i = k, j = (k + 1) % 3;
      mid[k] = 0.5 * (top.p[i] + top.p[j]);
      mnear[k] = tree.nearest(mid[k], kInf, top.near[i].distance <= top.near[j].distance ? top.near[i].face : top.near[j].face);
      consider(mid[k], mnear[k].distance, top.face);
    }
    // Children: the three corner triangles and the middle one (m01, m12, m20).
    const std::array<std::array<int, 3>, 4> kids = {{{0, 3, 5}, {3, 1, 4}, {5, 4, 2}, {3, 4, 5}}};
    for (const auto& kid : kids) {
      Piece c;
      for (int k = 0; k < 3; ++k) {
        const int i = kid[k];
        c.p[k] = i < 3 ? top.p[i] : mid[i - 3];
        c.near[k] = i < 3 ? top.near[i] : mnear[i - 3];
      }
      c.face = top.face;
      c.seq = seq++;
      bound_piece(c, tree);
      offer(std::move(c));
    }
  }
  r.upper_bound = std::max(settled, r.value);
  return r;
}

double vertex_hausdorff(const TriangleSurface& a, const TriangleTree& tree) {
  check_surface(a);
  double worst = 0;
  int hint = -1;
  std::vector<bool> seen(a.x.rows(), false);  // the corners of faces only: a vertex of no face is not on A
  for (Eigen::Index f = 0; f < a.faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = a.faces(f, k);
      if (seen[v]) continue;
      seen[v] = true;
      const auto n = tree.nearest(vertex(a, v), kInf, hint);
      worst = std::max(worst, n.distance), hint = n.face;
    }
  return worst;
}

double directed_mean_distance(const TriangleSurface& a, const TriangleTree& tree, const DistanceParams& params) {
  check_surface(a);
  if (params.mean_level < 0 || params.mean_level > 10)
    throw Error("mean distance: mean_level " + std::to_string(params.mean_level) + " outside 0..10");
  const int n = 1 << params.mean_level;  // segments per edge; n^2 equal sub-triangles
  double weighted = 0, area = 0, plain = 0;
  long points = 0;
  int hint = -1;
  for (Eigen::Index f = 0; f < a.faces.rows(); ++f) {
    const auto c = corners(a, static_cast<int>(f));
    const V3 e1 = c[1] - c[0], e2 = c[2] - c[0];
    const double w = 0.5 * e1.cross(e2).norm() / (double(n) * n);
    auto sample = [&](double s, double t) {
      const auto near = tree.nearest(c[0] + (s / n) * e1 + (t / n) * e2, kInf, hint);
      hint = near.face;
      weighted += w * near.distance, area += w, plain += near.distance, ++points;
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        sample(i + 1.0 / 3.0, j + 1.0 / 3.0);                       // upward sub-triangle
        if (i + j < n - 1) sample(i + 2.0 / 3.0, j + 2.0 / 3.0);    // downward sub-triangle
      }
  }
  return area > 0 ? weighted / area : plain / static_cast<double>(points);
}

SurfaceDistance surface_distance(const TriangleSurface& a, const TriangleSurface& b, const DistanceParams& params) {
  check_surface(a);
  check_surface(b);
  const TriangleTree ta(a), tb(b);
  SurfaceDistance d;
  d.a_to_b = directed_hausdorff(a, tb, params);
  d.b_to_a = directed_hausdorff(b, ta, params);
  d.hausdorff = std::max(d.a_to_b.value, d.b_to_a.value);
  d.hausdorff_upper = std::max(d.a_to_b.upper_bound, d.b_to_a.upper_bound);
  d.mean_a_to_b = directed_mean_distance(a, tb, params);
  d.mean_b_to_a = directed_mean_distance(b, ta, params);
  d.mean = 0.5 * (d.mean_a_to_b + d.mean_b_to_a);
  return d;
}

}  // namespace loom::experiments::analysis
