// The remesher: flip pass, split loop, collapse loop (METHOD.md §3).
#include "loom/remesh/remesher.hpp"

#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>
#include <vector>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/remesh/face_estimate.hpp"
#include "loom/remesh/operations.hpp"
#include "improve.hpp"

namespace loom::remesh {

using core::EdgeId;
using core::FaceId;
using core::HalfedgeId;
using core::Mesh;
using core::VertexId;

namespace {

// Stable key of an edge: its vertex indices, smaller first.
std::pair<std::uint32_t, std::uint32_t> edge_key(const Mesh& m, EdgeId e) {
  std::uint32_t a = m.vertex(e, 0).idx(), b = m.vertex(e, 1).idx();
  return {std::min(a, b), std::max(a, b)};
}

// True when an edge of the `active` faces wants to flip.
bool any_flip_wanted(MeshOperations& ops, const std::vector<FaceId>& active) {
  Mesh& m = ops.mesh().mesh();
  for (FaceId f : active) {
    if (m.is_removed(f)) continue;
    for (HalfedgeId h : CGAL::halfedges_around_face(m.halfedge(f), m))
      if (ops.should_flip(m.edge(h)) && ops.can_flip(m.edge(h)) == OpStatus::Done) return true;
  }
  return false;
}

// Flips in rounds of independent edges (no two share a face) among the edges of `active`
// faces, until none wants to flip. Returns the number of flips. When edges still want to flip
// after flip_round_factor x #vertices rounds (flips that cycle), the loop stops there with a
// valid mesh and counts the hit in `caps` (RemeshStats::flip_caps).
long flip_edges(MeshOperations& ops, std::vector<FaceId> active, long& caps) {
  Mesh& m = ops.mesh().mesh();
  const double factor = ops.params().flip_round_factor;
  const long cap = static_cast<long>(std::min(factor * m.number_of_vertices(), 1e15)) + 1;
  long flips = 0;
  std::vector<char> used;
  for (long round = 0; round < cap && !active.empty(); ++round) {
    std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, EdgeId>> cands;
    for (FaceId f : active) {
      if (m.is_removed(f)) continue;
      for (HalfedgeId h : CGAL::halfedges_around_face(m.halfedge(f), m)) {
        EdgeId e = m.edge(h);
        if (ops.should_flip(e)) cands.push_back({edge_key(m, e), e});
      }
    }
    std::sort(cands.begin(), cands.end());
    cands.erase(std::unique(cands.begin(), cands.end()), cands.end());
    used.assign(m.num_faces(), 0);
    std::vector<FaceId> next;
    for (const auto& c : cands) {
      HalfedgeId h = m.halfedge(c.second);
      FaceId f0 = m.face(h), f1 = m.face(m.opposite(h));
      if (used[f0.idx()] || used[f1.idx()]) continue;
      if (!ops.should_flip(c.second) || ops.flip(c.second) != OpStatus::Done) continue;
      used[f0.idx()] = used[f1.idx()] = 1;
      next.push_back(f0);
      next.push_back(f1);
      ++flips;
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    active.swap(next);
  }
  if (!active.empty() && any_flip_wanted(ops, active)) ++caps;
  return flips;
}

// Size of the edge (a, b) in the metric M (sqrt(u_abᵀ M u_ab)).
double size_in(const core::ClothMesh& cm, const core::SizingTensor& M, VertexId a, VertexId b) {
  const Eigen::Vector2d d(cm.u(a).x() - cm.u(b).x(), cm.u(a).y() - cm.u(b).y());
  return std::sqrt(std::max(0.0, d.dot(M * d)));
}

// The edge the split loop splits for the invalid edge e: e itself, unless a triangle on e has
// another edge f = (p, q) that is valid by its endpoints' tensors (edge_size <= 1) but has
// size > `limit` in Q = (M_p + M_q + 2 M_r) / 4, r the triangle's third vertex (an endpoint of
// e); then the largest such f (ties by vertex indices). Q is the mean of the metrics of the
// two edges (p, r) and (r, q), so with limit 2 (the triangle inequality) no apex r with that
// tensor can make both of them valid: every triangle on f keeps an invalid edge. That happens
// where the tensors jump (f on a boundary whose vertices have other tensors than those just
// inside): splitting e then only moves the apex toward f, round after round, until a rounded
// midpoint refuses the split, and the loop never converges. An f that is invalid itself is left
// to the loop (it is a candidate anyway), so on a constant field the redirect never acts.
EdgeId split_target(const MeshOperations& ops, const core::ClothMesh& cm, EdgeId e, double limit) {
  const Mesh& m = cm.mesh();
  EdgeId best = e;
  double best_size = 0;
  std::pair<std::uint32_t, std::uint32_t> best_key{};
  for (HalfedgeId h : {m.halfedge(e), m.opposite(m.halfedge(e))}) {
    if (m.is_border(h)) continue;
    for (HalfedgeId g : {m.next(h), m.prev(h)}) {
      const VertexId p = m.source(g), q = m.target(g), r = m.target(m.next(g));
      const core::SizingTensor Q = (cm.sizing(p) + cm.sizing(q) + 2 * cm.sizing(r)) / 4;
      const double s = size_in(cm, Q, p, q);
      if (s <= limit || ops.edge_size(g) > 1) continue;
      const auto key = edge_key(m, m.edge(g));
      if (s > best_size || (s == best_size && key < best_key)) {
        best = m.edge(g);
        best_size = s;
        best_key = key;
      }
    }
  }
  return best;
}

std::vector<FaceId> faces_around(const Mesh& m, VertexId v) {
  std::vector<FaceId> fs;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
    if (!m.is_border(h)) fs.push_back(m.face(h));
  std::sort(fs.begin(), fs.end());
  return fs;
}

RemeshStats run_remesh(core::ClothMesh& cm, const RemeshParams& params, AttributeTransfer transfer,
                       const FaceEstimate& estimate, bool improve, double smooth_below_deg) {
  check_face_budget(estimate, params.max_faces);  // before anything is allocated
  MeshOperations ops(cm, params, std::move(transfer));
  Mesh& m = cm.mesh();
  RemeshStats st;
  st.estimated_faces = estimate.faces;
  {
    std::vector<FaceId> all(m.faces().begin(), m.faces().end());
    st.flips += flip_edges(ops, all, st.flip_caps);  // METHOD.md §3 step 2
  }
  // Split loop: invalid edges by decreasing size, ties by vertex indices (§3 step 3). The mesh
  // may not grow past max_faces (the estimate said it would not; a field it undersampled can).
  const std::size_t face_limit = std::max<std::size_t>(params.max_faces, m.number_of_faces());
  for (; st.split_rounds < params.split_rounds_max; ++st.split_rounds) {
    std::vector<std::tuple<double, std::uint32_t, std::uint32_t>> invalid;
    for (EdgeId e : m.edges()) {
      double s = ops.edge_size(m.halfedge(e));
      if (s > 1) {
        auto k = edge_key(m, e);
        invalid.emplace_back(-s, k.first, k.second);
      }
    }
    if (invalid.empty()) {
      st.split_converged = true;
      break;
    }
    std::sort(invalid.begin(), invalid.end());
    for (const auto& [neg_s, a, b] : invalid) {
      HalfedgeId h = m.halfedge(VertexId(a), VertexId(b));
      if (h == Mesh::null_halfedge() || ops.edge_size(h) <= 1) continue;
      // A triangle on the edge whose other edge is valid by its endpoints but cannot be the
      // edge of a valid triangle splits that one first (split_target); the invalid edge stays
      // a candidate for the next round. When the redirected split is
      // refused (a rounded midpoint), the invalid edge is split instead.
      const EdgeId e = m.edge(h), t = split_target(ops, cm, e, params.split_redirect_size);
      SplitResult r = ops.split(t);
      if (t != e) {
        if (r.status == OpStatus::Done)
          ++st.split_redirects;
        else
          r = ops.split(e);
      }
      if (r.status != OpStatus::Done) continue;
      ++st.splits;
      st.flips += flip_edges(ops, faces_around(m, r.vertex), st.flip_caps);
      if (m.number_of_faces() > face_limit)
        throw RemeshError("split loop: the mesh grew to " + std::to_string(m.number_of_faces()) +
                          " triangles in round " + std::to_string(st.split_rounds + 1) + ", past the limit of " +
                          std::to_string(params.max_faces) + " (the estimate was " +
                          core::approx_count(st.estimated_faces) + "); raise remesh.max_faces (loom remesh --max-faces N)");
    }
  }
  if (!st.split_converged) {
    for (EdgeId e : m.edges()) st.invalid_edges_left += ops.edge_size(m.halfedge(e)) > 1;
    throw RemeshError("split loop did not finish: " + std::to_string(st.invalid_edges_left) +
                      " edges are still longer than 1 in the metric after " + std::to_string(params.split_rounds_max) +
                      " split rounds (" + std::to_string(st.splits) + " splits); raise remesh.split_rounds_max");
  }
  // Every edge is <= 1 now: from here on flips keep it so (the postcondition, remesher.hpp).
  ops.guard_flip_sizes(true);
  // Collapse loop: scan faces, try each edge in either direction, take the first legal
  // collapse, flip locally (§3 step 4).
  for (; st.collapse_rounds < params.collapse_rounds_max; ++st.collapse_rounds) {
    bool any = false;
    const std::size_t nf = m.num_faces();
    for (std::size_t fi = 0; fi < nf; ++fi) {
      FaceId f(static_cast<core::Mesh::size_type>(fi));
      if (m.is_removed(f)) continue;
      HalfedgeId h0 = m.halfedge(f), h = h0;
      bool done = false;
      for (int k = 0; k < 3 && !done; ++k, h = m.next(h)) {
        for (HalfedgeId g : {h, m.opposite(h)}) {
          if (!ops.collapse_sizes_ok(g)) continue;  // refused anyway; skips the link condition
          CollapseResult r = ops.collapse(g);
          if (r.status != OpStatus::Done) continue;
          ++st.collapses;
          st.flips += flip_edges(ops, faces_around(m, r.survivor), st.flip_caps);
          done = any = true;
          break;
        }
      }
    }
    if (!any) {
      st.collapse_converged = true;
      break;
    }
  }
  if (!st.collapse_converged) {
    // The loop hit collapse_rounds_max: the mesh is valid but may be finer than the field asks
    // for. Count the collapses still legal (a dry pass) so the caller can report it.
    for (HalfedgeId h : m.halfedges()) st.collapses_left += ops.can_collapse(h) == OpStatus::Done;
    st.collapse_converged = st.collapses_left == 0;
  }
  // Quality passes (remesher.hpp): smoothing of the worst elements, then quality swaps.
  if (improve) {
    const auto t0 = std::chrono::steady_clock::now();
    ImproveStats is;
    smooth_vertices(ops, params.improve, smooth_below_deg, &flip_edges, is);
    split_forced_corners(ops, params.improve, smooth_below_deg, &flip_edges, is);
    {
      // Worst-element collapses keep every edge <= 1 but not 1 - α (improve.hpp).
      RemeshParams tight = params;
      tight.collapse_hysteresis = 0;
      MeshOperations collapse_ops(cm, tight, ops.transfer());
      collapse_ops.guard_flip_sizes(true);
      collapse_worst(collapse_ops, params.improve, &flip_edges, is);
      st.world_refused_flips += collapse_ops.world_refused_flips();
      st.world_refused_collapses += collapse_ops.world_refused_collapses();
    }
    quality_swaps(ops, params.improve, is);
    st.relocations = is.relocations;
    st.quality_swaps = is.quality_swaps;
    st.corner_splits = is.corner_splits;
    st.worst_collapses = is.worst_collapses;
    st.flips += is.flips;
    st.flip_caps += is.flip_caps;
    st.relocation_world_max = is.world_displacement_max;
    st.improve_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  st.world_refused_flips += ops.world_refused_flips();
  st.world_refused_collapses += ops.world_refused_collapses();
  // Postcondition (remesher.hpp): every edge <= 1 in the metric. Guaranteed by the operations'
  // legality rules; checked here because a violation is a bug that quality telemetry would
  // otherwise only show as a share below 1.
  for (EdgeId e : m.edges()) st.invalid_edges_left += ops.edge_size(m.halfedge(e)) > 1;
  if (st.invalid_edges_left > 0)
    throw RemeshError("remesh postcondition failed: " + std::to_string(st.invalid_edges_left) +
                      " edges are longer than 1 in the metric after the collapse loop (" +
                      std::to_string(st.collapses) + " collapses, " + std::to_string(st.flips) +
                      " flips); this is a bug in the remesher");
  cm.collect_garbage();
  return st;
}

}  // namespace

void apply_metric(core::ClothMesh& cm, const MetricField& metric) {
  for (VertexId v : cm.mesh().vertices())
    cm.sizing(v) = metric(Eigen::Vector2d(cm.u(v).x(), cm.u(v).y()));
}

RemeshStats remesh(core::ClothMesh& cm, const RemeshParams& params, const SizingContext& ctx) {
  SizingStats sizing;
  compute_sizing(cm, params.sizing, ctx, &sizing);  // METHOD.md §3 step 1
  AttributeTransfer t;
  t.conserve_momentum = params.conserve_momentum;
  // The face estimate from the face tensors; the quality passes with the dynamic threshold.
  RemeshStats st = run_remesh(cm, params, t, estimate_faces(cm), params.improve.dynamic, params.improve.dynamic_below_deg);
  st.sizing = sizing;
  return st;
}

RemeshStats remesh_static(core::ClothMesh& cm, const RemeshParams& params, const MetricField& metric) {
  const FaceEstimate estimate = estimate_faces(cm, metric);
  apply_metric(cm, metric);
  AttributeTransfer t;
  t.metric = metric;
  t.conserve_momentum = params.conserve_momentum;
  return run_remesh(cm, params, t, estimate, true, params.improve.smooth_below_deg);
}

}  // namespace loom::remesh
