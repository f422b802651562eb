// Swept-box hierarchies and candidate pairs (see bvh.hpp).
#include "loom/physics/collision/bvh.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::physics::collision {
namespace {

constexpr int kLeafSize = 4;  // primitives per leaf
constexpr std::size_t kBoxChunk = 2048;  // boxes per chunk of the parallel box updates (a few ns each)

}  // namespace

void Bvh::build(const std::vector<Aabb>& boxes) {
  count_ = boxes.size();
  nodes_.clear();
  order_.resize(count_);
  std::iota(order_.begin(), order_.end(), 0);
  if (count_ == 0) return;
  nodes_.reserve(2 * count_ / kLeafSize + 2);
  build_node(boxes, 0, static_cast<int>(count_));
  refit(boxes);
}

int Bvh::build_node(const std::vector<Aabb>& boxes, int begin, int end) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[index].begin = begin, nodes_[index].end = end;
  if (end - begin <= kLeafSize) return index;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int i = begin; i < end; ++i) {
    const Eigen::Vector3d c = boxes[order_[i]].lo + boxes[order_[i]].hi;
    lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  }
  int axis;
  (hi - lo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  // Ties broken by index so the tree does not depend on the sort's internals.
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
    const double ca = boxes[a].lo[axis] + boxes[a].hi[axis], cb = boxes[b].lo[axis] + boxes[b].hi[axis];
    return ca < cb || (ca == cb && a < b);
  });
  const int left = build_node(boxes, begin, mid);
  const int right = build_node(boxes, mid, end);
  nodes_[index].left = left, nodes_[index].right = right;
  return index;
}

void Bvh::refit(const std::vector<Aabb>& boxes) {
  if (boxes.size() != count_)
    throw Error("bvh refit: " + std::to_string(boxes.size()) + " boxes, built over " + std::to_string(count_));
  leaf_boxes_.resize(count_);
  for (std::size_t k = 0; k < count_; ++k) leaf_boxes_[k] = boxes[order_[k]];
  // Children come after their parent, so a reverse sweep sees children first.
  for (int n = static_cast<int>(nodes_.size()) - 1; n >= 0; --n) {
    Node& node = nodes_[n];
    if (node.left < 0) {
      node.box = leaf_boxes_[node.begin];
      for (int i = node.begin + 1; i < node.end; ++i) node.box.expand(leaf_boxes_[i]);
    } else {
      node.box = nodes_[node.left].box;
      node.box.expand(nodes_[node.right].box);
    }
  }
}

bool Bvh::split_pair(const Bvh& other, std::array<int, 2> ab, std::vector<std::array<int, 2>>& next) const {
  // What overlaps_from does with the pair: dropped when the boxes are apart, kept when both are
  // leaves, else the larger (or the only inner) node replaced by its children.
  const auto [a, b] = ab;
  const Node& na = nodes_[a];
  const Node& nb = other.nodes_[b];
  if (!na.box.overlaps(nb.box)) return false;
  const bool leaf_a = na.left < 0, leaf_b = nb.left < 0;
  if (leaf_a && leaf_b) {
    next.push_back({a, b});
    return false;
  }
  if (leaf_b || (!leaf_a && na.end - na.begin >= nb.end - nb.begin))
    next.push_back({na.left, b}), next.push_back({na.right, b});
  else
    next.push_back({a, nb.left}), next.push_back({a, nb.right});
  return true;
}

std::vector<std::array<int, 2>> Bvh::split_overlaps(const Bvh& other, std::size_t parts) const {
  std::vector<std::array<int, 2>> level;
  if (nodes_.empty() || other.nodes_.empty()) return level;
  level.push_back({0, 0});
  // One level at a time, each pair replaced by what the traversal would do with it, until there
  // are enough.
  bool expanded = true;
  while (level.size() < parts && expanded) {
    expanded = false;
    std::vector<std::array<int, 2>> next;
    for (const auto& ab : level) expanded |= split_pair(other, ab, next);
    level.swap(next);
  }
  return level;
}

std::vector<std::array<int, 2>> Bvh::split_self_overlaps(std::size_t parts) const {
  std::vector<std::array<int, 2>> level;
  if (nodes_.empty()) return level;
  level.push_back({0, 0});
  bool expanded = true;
  while (level.size() < parts && expanded) {
    expanded = false;
    std::vector<std::array<int, 2>> next;
    for (const auto& [a, b] : level) {
      const Node& na = nodes_[a];
      if (a == b) {  // the pairs within node a: within each child, and across the two
        if (na.left < 0) {
          next.push_back({a, a});
        } else {
          next.push_back({na.left, na.left}), next.push_back({na.right, na.right});
          next.push_back({na.left, na.right}), expanded = true;
        }
        continue;
      }
      expanded |= split_pair(*this, {a, b}, next);
    }
    level.swap(next);
  }
  return level;
}

std::vector<std::array<int, 2>> mesh_edges(const Eigen::MatrixXi& faces) {
  std::vector<std::array<int, 2>> edges;
  edges.reserve(3 * faces.rows());
  for (int f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces(f, k), b = faces(f, (k + 1) % 3);
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  return edges;
}

SweptMesh::SweptMesh(const Eigen::MatrixXi& faces, int vertex_count) : faces_(faces), vertex_count_(vertex_count) {
  if (faces.rows() > 0 && faces.cols() != 3) throw Error("swept mesh: faces must have 3 columns");
  for (int f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (faces(f, k) < 0 || faces(f, k) >= vertex_count)
        throw Error("swept mesh: face " + std::to_string(f) + " uses vertex " + std::to_string(faces(f, k)) +
                    " out of range (" + std::to_string(vertex_count) + " vertices)");
  edges_ = mesh_edges(faces);
  // Each face's three edges found in the sorted list; faces visited in order, so each edge's
  // faces come out in face order (a face with a repeated vertex twice for an edge it repeats).
  const auto edge_of = [&](int a, int b) {
    const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
    return static_cast<std::size_t>(std::lower_bound(edges_.begin(), edges_.end(), key) - edges_.begin());
  };
  edge_face_start_.assign(edges_.size() + 1, 0);
  for (int f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) ++edge_face_start_[edge_of(faces(f, k), faces(f, (k + 1) % 3)) + 1];
  for (std::size_t e = 0; e < edges_.size(); ++e) edge_face_start_[e + 1] += edge_face_start_[e];
  edge_faces_.resize(static_cast<std::size_t>(edge_face_start_.back()));
  std::vector<int> fill(edge_face_start_.begin(), edge_face_start_.end() - 1);
  for (int f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) edge_faces_[static_cast<std::size_t>(fill[edge_of(faces(f, k), faces(f, (k + 1) % 3))]++)] = f;
}

void SweptMesh::update(const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1, double padding) {
  if (x0.rows() != vertex_count_ || x1.rows() != vertex_count_ || x0.cols() != 3 || x1.cols() != 3)
    throw Error("swept mesh: positions must be " + std::to_string(vertex_count_) + " x 3");
  if (!(padding >= 0)) throw Error("swept mesh: padding must be >= 0");
  vertex_boxes_.resize(vertex_count_);
  core::parallel_for(
      static_cast<std::size_t>(vertex_count_),
      [&](std::size_t v) {
        Aabb& b = vertex_boxes_[v];
        const auto i = static_cast<Eigen::Index>(v);
        b.lo = x0.row(i).transpose().cwiseMin(x1.row(i).transpose());
        b.hi = x0.row(i).transpose().cwiseMax(x1.row(i).transpose());
        if (!b.lo.allFinite() || !b.hi.allFinite()) throw Error("swept mesh: vertex " + std::to_string(v) + " is not finite");
        if (padding > 0)
          for (int c = 0; c < 3; ++c)  // rounded outwards, so the padding is never short
            b.lo[c] = std::nextafter(b.lo[c] - padding, -HUGE_VAL), b.hi[c] = std::nextafter(b.hi[c] + padding, HUGE_VAL);
      },
      kBoxChunk);
  edge_boxes_.resize(edges_.size());
  core::parallel_for(
      edges_.size(),
      [&](std::size_t e) {
        edge_boxes_[e] = vertex_boxes_[edges_[e][0]];
        edge_boxes_[e].expand(vertex_boxes_[edges_[e][1]]);
      },
      kBoxChunk);
  face_boxes_.resize(faces_.rows());
  core::parallel_for(
      static_cast<std::size_t>(faces_.rows()),
      [&](std::size_t f) {
        const auto i = static_cast<Eigen::Index>(f);
        face_boxes_[f] = vertex_boxes_[faces_(i, 0)];
        face_boxes_[f].expand(vertex_boxes_[faces_(i, 1)]);
        face_boxes_[f].expand(vertex_boxes_[faces_(i, 2)]);
      },
      kBoxChunk);
  refit_trees();
}

void SweptMesh::refit_trees() {
  // the three trees are independent: built or refitted at once
  Bvh* trees[] = {&vertex_bvh_, &edge_bvh_, &face_bvh_};
  const std::vector<Aabb>* boxes[] = {&vertex_boxes_, &edge_boxes_, &face_boxes_};
  const bool build = !built_;
  core::parallel_for(3, [&](std::size_t t) { build ? trees[t]->build(*boxes[t]) : trees[t]->refit(*boxes[t]); }, 1);
  built_ = true;
}

namespace {

// update_interior_proximity's rounding margins. The closest points are computed in doubles, so
// a kept pair's joining vector is perpendicular to the primitives, and its foot inside them, only
// to within rounding: a few ulps of the distance and the primitive's size (the edge-edge
// parameter's error along nearly parallel edges moves the points along the edges, where the
// joining vector stays perpendicular to first order; faces are well conditioned, see below), and
// of the coordinates through the differences of positions, amplified up to 1 / kInteriorBoxFlatFace.
// The margins are 1e-6 of the first (eight orders above them) and 1e-10 of the coordinates (two
// orders above 1e4 ulps), so that a sheet far from the origin keeps its tight boxes.
constexpr double kInteriorBoxMargin = 1e-6;
constexpr double kInteriorBoxCoordinateMargin = 1e-10;
// Faces with |(b - a) x (c - a)| below this times their longest squared edge length take the
// full growth: their normal and closest-point weights are too ill-conditioned to bound.
constexpr double kInteriorBoxFlatFace = 1e-4;

// The box of points lo..hi grown by pad[c] along axis c, rounded outwards.
Aabb grown(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& pad) {
  Aabb b;
  for (int c = 0; c < 3; ++c)
    b.lo[c] = std::nextafter(lo[c] - pad[c], -HUGE_VAL), b.hi[c] = std::nextafter(hi[c] + pad[c], HUGE_VAL);
  return b;
}

}  // namespace

void SweptMesh::update_interior_proximity(const Eigen::MatrixXd& x, double distance) {
  if (x.rows() != vertex_count_ || x.cols() != 3)
    throw Error("swept mesh: positions must be " + std::to_string(vertex_count_) + " x 3");
  if (!(distance > 0) || !std::isfinite(distance))
    throw Error("swept mesh: proximity distance must be positive and finite");
  const double d = distance;
  vertex_boxes_.resize(vertex_count_);
  for (int v = 0; v < vertex_count_; ++v) {
    if (!x.row(v).allFinite()) throw Error("swept mesh: vertex " + std::to_string(v) + " is not finite");
    vertex_boxes_[v].lo = vertex_boxes_[v].hi = x.row(v).transpose();
  }
  edge_boxes_.resize(edges_.size());
  for (std::size_t e = 0; e < edges_.size(); ++e) {
    const Eigen::Vector3d a = x.row(edges_[e][0]).transpose(), b = x.row(edges_[e][1]).transpose();
    const Eigen::Vector3d u = b - a;
    const double length = u.norm();
    Eigen::Vector3d pad = Eigen::Vector3d::Constant(0.5 * d);  // the cap: update(x, x, d / 2)
    if (length > 0) {
      const double coordinates = std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
      const double margin = kInteriorBoxMargin * (d + length) + kInteriorBoxCoordinateMargin * coordinates;
      for (int c = 0; c < 3; ++c) {
        // sqrt(1 - u_c^2) from the other two components: no cancellation near an axis
        const double across = std::hypot(u[(c + 1) % 3], u[(c + 2) % 3]) / length;
        pad[c] = std::min(pad[c], 0.5 * d * across + margin);
      }
    }
    edge_boxes_[e] = grown(a.cwiseMin(b), a.cwiseMax(b), pad);
  }
  face_boxes_.resize(faces_.rows());
  for (int f = 0; f < faces_.rows(); ++f) {
    const Eigen::Vector3d a = x.row(faces_(f, 0)).transpose(), b = x.row(faces_(f, 1)).transpose(),
                          c = x.row(faces_(f, 2)).transpose();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double area2 = n.norm();
    const double coordinates =
        std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), c.cwiseAbs().maxCoeff()});
    const double margin = kInteriorBoxMargin * (d + std::sqrt(longest2)) + kInteriorBoxCoordinateMargin * coordinates;
    // The cap, d plus the margin: a vertex's computed distance below d can be an ulp or two
    // above d in exact arithmetic (an axis-aligned face's normal component is exactly 1).
    Eigen::Vector3d pad = Eigen::Vector3d::Constant(d + margin);
    if (area2 > kInteriorBoxFlatFace * longest2)
      for (int k = 0; k < 3; ++k) pad[k] = std::min(d + margin, d * std::fabs(n[k]) / area2 + margin);
    face_boxes_[f] = grown(a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c), pad);
  }
  refit_trees();
}

namespace {

// Sorts index pairs lexicographically: an LSD radix sort on (first, second) as one 64-bit key,
// 16 bits a pass, passes whose digit is the same for every key skipped. Candidate lists run to
// hundreds of thousands of pairs per step; comparison sorting them was a tenth of a run's time.
void sort_pairs(std::vector<std::array<int, 2>>& p) {
  const std::size_t n = p.size();
  if (n < 64) {
    std::sort(p.begin(), p.end());
    return;
  }
  std::vector<std::uint64_t> keys(n), tmp(n);
  std::uint64_t all_or = 0, all_and = ~std::uint64_t(0);
  for (std::size_t i = 0; i < n; ++i) {
    keys[i] = (std::uint64_t(std::uint32_t(p[i][0])) << 32) | std::uint32_t(p[i][1]);
    all_or |= keys[i], all_and &= keys[i];
  }
  std::vector<std::size_t> count(1 << 16);
  for (int shift = 0; shift < 64; shift += 16) {
    if ((((all_or ^ all_and) >> shift) & 0xffff) == 0) continue;  // every key has this digit
    std::fill(count.begin(), count.end(), 0);
    for (std::uint64_t k : keys) ++count[(k >> shift) & 0xffff];
    std::size_t sum = 0;
    for (std::size_t& c : count) {
      const std::size_t here = c;
      c = sum, sum += here;
    }
    for (std::uint64_t k : keys) tmp[count[(k >> shift) & 0xffff]++] = k;
    keys.swap(tmp);
  }
  for (std::size_t i = 0; i < n; ++i) p[i] = {int(keys[i] >> 32), int(keys[i] & 0xffffffffu)};
}

bool face_has(const Eigen::MatrixXi& faces, int f, int v) {
  return faces(f, 0) == v || faces(f, 1) == v || faces(f, 2) == v;
}

void require_updated(const SweptMesh& m) {
  if (static_cast<int>(m.vertex_boxes().size()) != m.vertex_count())
    throw Error("swept mesh: update() positions before asking for pairs");
}

using PairList = std::vector<std::array<int, 2>>;

// Parts of a traversal run in parallel: enough to balance a few dozen threads over parts of very
// different sizes, few enough that splitting costs nothing next to the traversal.
constexpr std::size_t kTraversalParts = 128;

// The pairs report(i, j, out) appends for every overlapping (i of a, j of b), sorted: the
// traversal's parts in parallel, each into its own buffer, concatenated in part order, then
// sorted (the pairs are distinct, so the sorted list is the same however they were found).
template <class Report>
PairList parallel_overlaps(const Bvh& a, const Bvh& b, Report&& report) {
  if (a.size() == 0 || b.size() == 0) return {};
  const PairList parts = a.split_overlaps(b, kTraversalParts);
  PairList out = core::parallel_collect<std::array<int, 2>>(
      parts.size(), [&](std::size_t k, PairList& found) { a.overlaps_from(b, parts[k], [&](int i, int j) { report(i, j, found); }); },
      1);
  sort_pairs(out);
  return out;
}

// The same within one tree (i < j).
template <class Report>
PairList parallel_self_overlaps(const Bvh& t, Report&& report) {
  if (t.size() == 0) return {};
  const PairList parts = t.split_self_overlaps(kTraversalParts);
  PairList out = core::parallel_collect<std::array<int, 2>>(
      parts.size(), [&](std::size_t k, PairList& found) { t.self_overlaps_from(parts[k], [&](int i, int j) { report(i, j, found); }); },
      1);
  sort_pairs(out);
  return out;
}

void keep(int i, int j, PairList& out) { out.push_back({i, j}); }

}  // namespace

CandidatePairs candidate_pairs(const SweptMesh& a, const SweptMesh& b) {
  require_updated(a), require_updated(b);
  CandidatePairs out;
  out.vertex_face = parallel_overlaps(a.vertex_bvh(), b.face_bvh(), keep);
  out.face_vertex = parallel_overlaps(a.face_bvh(), b.vertex_bvh(), keep);
  out.edge_edge = parallel_overlaps(a.edge_bvh(), b.edge_bvh(), keep);
  return out;
}

CandidatePairs self_candidate_pairs(const SweptMesh& mesh) {
  const PairFilter all = [](int, int) { return true; };
  return self_candidate_pairs(mesh, all, all);
}

CandidatePairs self_candidate_pairs(const SweptMesh& mesh, const PairFilter& keep_vertex_face,
                                    const PairFilter& keep_edge_edge) {
  require_updated(mesh);
  CandidatePairs out;
  const auto& faces = mesh.faces();
  const auto& edges = mesh.edges();
  out.vertex_face = parallel_overlaps(mesh.vertex_bvh(), mesh.face_bvh(), [&](int v, int f, PairList& found) {
    if (!face_has(faces, f, v) && keep_vertex_face(v, f)) found.push_back({v, f});
  });
  out.edge_edge = parallel_self_overlaps(mesh.edge_bvh(), [&](int e, int g, PairList& found) {
    const auto& p = edges[e];
    const auto& q = edges[g];
    if (p[0] != q[0] && p[0] != q[1] && p[1] != q[0] && p[1] != q[1] && keep_edge_edge(e, g)) found.push_back({e, g});
  });
  return out;
}

std::vector<std::array<int, 2>> face_pairs(const SweptMesh& a, const SweptMesh& b) {
  require_updated(a), require_updated(b);
  return parallel_overlaps(a.face_bvh(), b.face_bvh(), keep);
}

std::vector<std::array<int, 2>> self_face_pairs(const SweptMesh& mesh) {
  require_updated(mesh);
  const auto& faces = mesh.faces();
  return parallel_self_overlaps(mesh.face_bvh(), [&](int f, int g, PairList& found) {
    for (int k = 0; k < 3; ++k)
      if (face_has(faces, g, faces(f, k))) return;
    found.push_back({f, g});
  });
}

}  // namespace loom::physics::collision
