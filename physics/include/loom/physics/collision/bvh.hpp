#pragma once
// Broad phase (METHOD.md §5): bounding-volume hierarchies of swept axis-aligned boxes over the
// vertices, edges and faces of a triangle mesh given as flat arrays, refitted each step, and the
// candidate vertex-face and edge-edge pairs whose boxes overlap (adjacent primitives skipped).
// CGAL-free; the traversal order is fixed, so results are reproducible.
#include <array>
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace loom::physics::collision {

struct Aabb {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(0), hi = Eigen::Vector3d::Constant(0);
  bool overlaps(const Aabb& o) const {
    return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all();
  }
  void expand(const Aabb& o) { lo = lo.cwiseMin(o.lo), hi = hi.cwiseMax(o.hi); }
};

// A hierarchy over a fixed list of boxes: built once (median splits on the longest axis of the
// box centres), refitted when the boxes move.
class Bvh {
 public:
  void build(const std::vector<Aabb>& boxes);
  // Same number of boxes as at build; keeps the tree, recomputes the node boxes.
  void refit(const std::vector<Aabb>& boxes);
  std::size_t size() const { return count_; }
  // Calls f(i, j) for every i of this tree and j of `other` whose boxes overlap.
  template <class F>
  void overlaps(const Bvh& other, F&& f) const;
  // Calls f(i, j), i < j, for every overlapping pair within this tree.
  template <class F>
  void self_overlaps(F&& f) const;
  // The traversals above split into independent parts, for running them in parallel: node
  // pairs (this tree's node, other's node) from the first levels of the traversal, expanded
  // breadth-first in a fixed order until there are at least `parts` of them (or none can be
  // expanded); the traversals from them (overlaps_from, self_overlaps_from) together report
  // exactly the pairs of the whole traversal. The split depends on the trees only.
  std::vector<std::array<int, 2>> split_overlaps(const Bvh& other, std::size_t parts) const;
  std::vector<std::array<int, 2>> split_self_overlaps(std::size_t parts) const;
  template <class F>
  void overlaps_from(const Bvh& other, std::array<int, 2> start, F&& f) const;
  template <class F>
  void self_overlaps_from(std::array<int, 2> start, F&& f) const;

 private:
  struct Node {
    Aabb box;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // leaf: primitives order_[begin, end)
  };
  int build_node(const std::vector<Aabb>& boxes, int begin, int end);
  // One step of splitting a traversal of (this node a, other's node b); whether it expanded.
  bool split_pair(const Bvh& other, std::array<int, 2> ab, std::vector<std::array<int, 2>>& next) const;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Aabb> leaf_boxes_;  // the boxes of the primitives, in order_
  std::size_t count_ = 0;
};

// The unique edges (sorted vertex pair, sorted list) of a triangle list (m x 3).
std::vector<std::array<int, 2>> mesh_edges(const Eigen::MatrixXi& faces);

// The swept boxes of a mesh's vertices, edges and faces over x0 -> x1 (n x 3 each), grown by
// `padding` (m) on every side, with their hierarchies.
class SweptMesh {
 public:
  SweptMesh(const Eigen::MatrixXi& faces, int vertex_count);
  // Recomputes the boxes from the positions (the first call builds, later calls refit).
  void update(const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1, double padding);
  // Boxes for the interior proximity pairs closer than `distance` at positions x (n x 3): the
  // pairs self_proximity and proximity keep with `interior_only`. Every such pair's boxes
  // overlap, and far fewer others' do than with update(x, x, distance / 2):
  //  - a vertex's box is its point;
  //  - a face's box bounds its prism (the face swept by +-distance along its unit normal n), so
  //    it grows by distance * |n_c| along axis c: a vertex whose closest point is inside the face
  //    is at most `distance` from it along n;
  //  - an edge's box grows by distance/2 * sqrt(1 - u_c^2) along axis c (u its unit direction):
  //    interior closest points of two edges are joined perpendicularly to both, so the joining
  //    vector's c-component is at most distance * min(sqrt(1 - u_c^2), sqrt(1 - v_c^2)).
  // Each growth has a margin for rounding (kInteriorBoxMargin in bvh.cpp) and is capped at the
  // growth of update(x, x, distance / 2): distance / 2 for edges, distance plus the margin for
  // faces (their vertices get none); faces of nearly zero area and zero-length edges take the
  // cap. A flat axis-aligned sheet then has at most one vertex-face candidate per face (the far
  // corner of its grid cell, on its box), a bent one a tenth as many as before, and both about
  // half the edge-edge candidates.
  void update_interior_proximity(const Eigen::MatrixXd& x, double distance);
  const Eigen::MatrixXi& faces() const { return faces_; }
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  // The faces incident to edge e, in face order: edge_faces()[edge_face_start()[e] ..
  // edge_face_start()[e + 1]) (one on a boundary, two inside a manifold mesh, more where the
  // mesh is not manifold; a face with a repeated vertex can be listed twice).
  const std::vector<int>& edge_face_start() const { return edge_face_start_; }
  const std::vector<int>& edge_faces() const { return edge_faces_; }
  int vertex_count() const { return vertex_count_; }
  const std::vector<Aabb>& vertex_boxes() const { return vertex_boxes_; }
  const std::vector<Aabb>& edge_boxes() const { return edge_boxes_; }
  const std::vector<Aabb>& face_boxes() const { return face_boxes_; }
  const Bvh& vertex_bvh() const { return vertex_bvh_; }
  const Bvh& edge_bvh() const { return edge_bvh_; }
  const Bvh& face_bvh() const { return face_bvh_; }

 private:
  void refit_trees();  // builds the hierarchies at the first update, refits them later
  Eigen::MatrixXi faces_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<int> edge_face_start_, edge_faces_;
  int vertex_count_;
  bool built_ = false;
  std::vector<Aabb> vertex_boxes_, edge_boxes_, face_boxes_;
  Bvh vertex_bvh_, edge_bvh_, face_bvh_;
};

// Candidate pairs, sorted. The traversals run in parallel from a fixed split (split_overlaps),
// each part into its own buffer (core/parallel.hpp); the pairs are then sorted, so the lists are
// the same for any thread count. Between two meshes A and B: vertex_face holds (vertex of A, face of
// B), face_vertex (face of A, vertex of B), edge_edge (edge of A, edge of B), edges indexing
// SweptMesh::edges(). Within one mesh: vertex_face (vertex, face) with the vertex not a corner
// of the face, edge_edge (e, f) with e < f and no shared vertex; face_vertex is empty.
struct CandidatePairs {
  std::vector<std::array<int, 2>> vertex_face, face_vertex, edge_edge;
};
CandidatePairs candidate_pairs(const SweptMesh& a, const SweptMesh& b);
CandidatePairs self_candidate_pairs(const SweptMesh& mesh);
// The same pairs filtered during the traversal: only those keep_vertex_face(v, f) and
// keep_edge_edge(e, g) accept are stored, so candidates a narrow phase rejects are never stored
// or sorted (a smooth fine sheet has millions per step and keeps none). Equal to filtering
// self_candidate_pairs(mesh) afterwards, in the same order. The filters run concurrently and
// must not modify shared state.
using PairFilter = std::function<bool(int, int)>;
CandidatePairs self_candidate_pairs(const SweptMesh& mesh, const PairFilter& keep_vertex_face,
                                    const PairFilter& keep_edge_edge);

// Overlapping face pairs: between meshes (face of A, face of B), or within one mesh (f < g,
// faces sharing a vertex skipped).
std::vector<std::array<int, 2>> face_pairs(const SweptMesh& a, const SweptMesh& b);
std::vector<std::array<int, 2>> self_face_pairs(const SweptMesh& mesh);

template <class F>
void Bvh::overlaps(const Bvh& other, F&& f) const {
  if (nodes_.empty() || other.nodes_.empty()) return;
  overlaps_from(other, {0, 0}, f);
}

template <class F>
void Bvh::overlaps_from(const Bvh& other, std::array<int, 2> start, F&& f) const {
  std::vector<std::array<int, 2>> stack{start};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    const Node& na = nodes_[a];
    const Node& nb = other.nodes_[b];
    if (!na.box.overlaps(nb.box)) continue;
    const bool leaf_a = na.left < 0, leaf_b = nb.left < 0;
    if (leaf_a && leaf_b) {
      for (int i = na.begin; i < na.end; ++i)
        for (int j = nb.begin; j < nb.end; ++j)
          if (leaf_boxes_[i].overlaps(other.leaf_boxes_[j])) f(order_[i], other.order_[j]);
    } else if (leaf_b || (!leaf_a && na.end - na.begin >= nb.end - nb.begin)) {
      stack.push_back({na.right, b}), stack.push_back({na.left, b});
    } else {
      stack.push_back({a, nb.right}), stack.push_back({a, nb.left});
    }
  }
}

template <class F>
void Bvh::self_overlaps(F&& f) const {
  if (nodes_.empty()) return;
  self_overlaps_from({0, 0}, f);
}

template <class F>
void Bvh::self_overlaps_from(std::array<int, 2> start, F&& f) const {
  // (a, a) visits the pairs within node a; (a, b), a != b, the pairs across two disjoint nodes.
  std::vector<std::array<int, 2>> stack{start};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    const Node& na = nodes_[a];
    const Node& nb = nodes_[b];
    if (a == b) {
      if (na.left < 0) {
        for (int i = na.begin; i < na.end; ++i)
          for (int j = i + 1; j < na.end; ++j)
            if (leaf_boxes_[i].overlaps(leaf_boxes_[j]))
              f(std::min(order_[i], order_[j]), std::max(order_[i], order_[j]));
      } else {
        stack.push_back({na.left, na.right});
        stack.push_back({na.right, na.right});
        stack.push_back({na.left, na.left});
      }
      continue;
    }
    if (!na.box.overlaps(nb.box)) continue;
    const bool leaf_a = na.left < 0, leaf_b = nb.left < 0;
    if (leaf_a && leaf_b) {
      for (int i = na.begin; i < na.end; ++i)
        for (int j = nb.begin; j < nb.end; ++j)
          if (leaf_boxes_[i].overlaps(leaf_boxes_[j]))
            f(std::min(order_[i], order_[j]), std::max(order_[i], order_[j]));
    } else if (leaf_b || (!leaf_a && na.end - na.begin >= nb.end - nb.begin)) {
      stack.push_back({na.right, b}), stack.push_back({na.left, b});
    } else {
      stack.push_back({a, nb.right}), stack.push_back({a, nb.left});
    }
  }
}

}  // namespace loom::physics::collision
