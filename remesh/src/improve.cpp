// Quality passes after the collapse loop: smoothing, corner splits, worst-element collapses and
// quality swaps (issue 16).
#include "improve.hpp"

#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include "eigen_points.hpp"

namespace loom::remesh {

using core::EdgeId;
using core::FaceId;
using core::HalfedgeId;
using core::Mesh;
using core::VertexId;

namespace {

constexpr double kDegree = M_PI / 180;

// Cosine of the smallest metric angle of face f, in the mean of its vertices' tensors (as
// measure_quality), angles at forced corners left out.
double face_max_cosine(const core::ClothMesh& cm, FaceId f) {
  const auto vs = cm.face_vertices(f);
  const core::SizingTensor M = (cm.sizing(vs[0]) + cm.sizing(vs[1]) + cm.sizing(vs[2])) / 3;
  const core::Mesh& m = cm.mesh();
  const std::array<bool, 3> skip = {forced_corner(m, vs[0]), forced_corner(m, vs[1]), forced_corner(m, vs[2])};
  return metric_max_cosine(ev(cm.u(vs[0])), ev(cm.u(vs[1])), ev(cm.u(vs[2])), M, skip);
}

Eigen::Vector2d neighbour_centroid(const core::ClothMesh& cm, VertexId v) {
  const Mesh& m = cm.mesh();
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  int n = 0;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m)) {
    c += ev(cm.u(m.source(h)));
    ++n;
  }
  return c / n;
}

// The compass search of try_move: directions evenly spaced in the vertex's metric, the first
// step this fraction of a unit metric edge (then halved smooth_backtracks times). Constants of
// the search pattern, like the halving itself, not method thresholds.
constexpr int kCompassDirections = 8;
constexpr double kCompassFirstStep = 0.25;

// S = M^(1/2) of a 2x2 symmetric positive definite M in closed form; false when M is not.
bool metric_sqrt(const core::SizingTensor& M, Eigen::Matrix2d& S) {
  const double det = M.determinant(), tr = M.trace();
  if (!(det > 0) || !(tr > 0)) return false;
  const double sd = std::sqrt(det);
  S = (M + sd * Eigen::Matrix2d::Identity()) / std::sqrt(tr + 2 * sd);
  return true;
}

// Tries the ideal point, then the neighbours' centroid, each at 1, 1/2, 1/4, ... of the way,
// then a compass search around the vertex.
bool try_move(MeshOperations& ops, VertexId v, int backtracks) {
  core::ClothMesh& cm = ops.mesh();
  const Eigen::Vector2d u0 = ev(cm.u(v));
  Eigen::Vector2d targets[2];
  int n = 0;
  if (ideal_point(cm, v, targets[n])) ++n;
  targets[n++] = neighbour_centroid(cm, v);
  for (int t = 0; t < n; ++t) {
    double step = 1;
    for (int k = 0; k <= backtracks; ++k, step /= 2) {
      const OpStatus s = ops.relocate(v, u0 + step * (targets[t] - u0));
      if (s == OpStatus::Done) return true;
      if (s == OpStatus::Pinned || s == OpStatus::BoundaryCorner || s == OpStatus::Removed) return false;
    }
  }
  Eigen::Matrix2d S;
  if (!metric_sqrt(cm.sizing(v), S)) return false;
  const Eigen::Matrix2d Si = S.inverse();
  double step = kCompassFirstStep;
  for (int k = 0; k <= backtracks; ++k, step /= 2)
    for (int d = 0; d < kCompassDirections; ++d) {
      const double a = d * 2 * M_PI / kCompassDirections;
      if (ops.relocate(v, u0 + step * (Si * Eigen::Vector2d(std::cos(a), std::sin(a)))) == OpStatus::Done) return true;
    }
  return false;
}

}  // namespace

bool ideal_point(const core::ClothMesh& cm, VertexId v, Eigen::Vector2d& target) {
  const Mesh& m = cm.mesh();
  if (m.is_removed(v) || m.is_isolated(v)) return false;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
    if (m.is_border(g)) continue;
    // Face (v, p, q) counter-clockwise: g ends at v, next(g) leaves v for p, q = source(g).
    const VertexId p = m.target(m.next(g)), q = m.source(g);
    const core::SizingTensor M = (cm.sizing(v) + cm.sizing(p) + cm.sizing(q)) / 3;
    Eigen::Matrix2d S;
    if (!metric_sqrt(M, S)) return false;
    const Eigen::Matrix2d Si = S.inverse();
    Eigen::Matrix2d R;
    R << 0, -1, 1, 0;  // +90°: v lies left of p -> q
    const Eigen::Vector2d up = ev(cm.u(p)), uq = ev(cm.u(q));
    sum += 0.5 * (up + uq) + (std::sqrt(3.0) / 2) * (Si * R * S * (uq - up));
    ++n;
  }
  if (n == 0) return false;
  target = sum / n;
  return target.allFinite();
}

namespace {

// The largest cosine (smallest metric angle) over the faces touching any of `vs`.
double region_max_cosine(const core::ClothMesh& cm, const std::vector<VertexId>& vs) {
  const Mesh& m = cm.mesh();
  double worst = -1;
  for (VertexId v : vs)
    for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
      if (!m.is_border(h)) worst = std::max(worst, face_max_cosine(cm, m.face(h)));
  return worst;
}

}  // namespace

void split_forced_corners(MeshOperations& ops, const ImproveParams& p, double below_deg, FlipLoop flip,
                          ImproveStats& st) {
  if (!(p.corner_split_below_deg > 0) || p.smooth_sweeps == 0) return;  // a split needs smoothing
  core::ClothMesh& cm = ops.mesh();
  Mesh& m = cm.mesh();
  const double cos_below = std::cos(p.corner_split_below_deg * kDegree);
  // The interior edge to split for corner v, or the null edge.
  const auto corner_edge = [&](VertexId v) {
    if (m.is_removed(v) || !forced_corner(m, v)) return Mesh::null_edge();
    for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
      if (m.is_border(g)) continue;
      // The corner's one triangle (v, a, b): g ends at v, next(g) leaves it for a, b = source(g).
      const HalfedgeId ab = m.next(m.next(g));
      if (m.is_border(m.opposite(ab))) return Mesh::null_edge();  // a lone triangle
      const VertexId a = m.target(m.next(g)), b = m.source(g);
      const core::SizingTensor M = (cm.sizing(v) + cm.sizing(a) + cm.sizing(b)) / 3;
      const bool small = metric_max_cosine(ev(cm.u(v)), ev(cm.u(a)), ev(cm.u(b)), M, {true, false, false}) > cos_below;
      return small ? m.edge(ab) : Mesh::null_edge();
    }
    return Mesh::null_edge();
  };
  std::vector<VertexId> corners;
  for (VertexId v : m.vertices())
    if (corner_edge(v) != Mesh::null_edge()) corners.push_back(v);
  for (VertexId v : corners) {
    const EdgeId e = corner_edge(v);  // again: an earlier split may have changed it
    if (e == Mesh::null_edge()) continue;
    // The split leaves the corner side's small angles as they are and halves the far apex's
    // angle; whether smoothing the new vertex then does better is tried on a copy, which
    // replaces the mesh only when the smallest metric angle over the faces touching the corner,
    // the edge's ends, the far apex and the new vertex rose by more than smooth_min_gain_deg.
    const HalfedgeId h = m.halfedge(e);
    std::vector<VertexId> region = {v, m.source(h), m.target(h), m.target(m.next(h)), m.target(m.next(m.opposite(h)))};
    const double before = region_max_cosine(cm, region);
    core::ClothMesh trial = cm;  // same indices
    MeshOperations tops(trial, ops.params(), ops.transfer());
    tops.guard_flip_sizes(ops.flip_sizes_guarded());
    const SplitResult r = tops.split(e);
    if (r.status != OpStatus::Done) continue;
    ImproveStats ts;
    std::vector<FaceId> around;
    for (HalfedgeId q : CGAL::halfedges_around_target(r.vertex, trial.mesh()))
      if (!trial.mesh().is_border(q)) around.push_back(trial.mesh().face(q));
    ts.flips += flip(tops, around, ts.flip_caps);
    const std::vector<VertexId> created = {r.vertex};
    smooth_vertices(tops, p, below_deg, flip, ts, &created);
    region.push_back(r.vertex);
    const double after = region_max_cosine(trial, region);
    if (!(after < before && std::acos(after) > std::acos(before) + p.smooth_min_gain_deg * kDegree)) continue;
    cm = std::move(trial);
    ++st.corner_splits;
    st.relocations += ts.relocations;
    st.flips += ts.flips;
    st.flip_caps += ts.flip_caps;
    st.world_displacement_max = std::max(st.world_displacement_max, ts.world_displacement_max);
  }
}

void smooth_vertices(MeshOperations& ops, const ImproveParams& p, double below_deg, FlipLoop flip, ImproveStats& st,
                     const std::vector<VertexId>* only) {
  core::ClothMesh& cm = ops.mesh();
  Mesh& m = cm.mesh();
  const double cos_below = std::cos(below_deg * kDegree);
  const double aspect_min = ops.params().sizing.aspect_min;
  std::vector<char> dirty;  // the candidates of sweeps after the first (and of the first with `only`)
  if (only) {
    dirty.assign(m.num_vertices(), 0);
    for (VertexId v : *only)
      if (!m.is_removed(v)) {
        dirty[v.idx()] = 1;
        for (HalfedgeId h : CGAL::halfedges_around_target(v, m)) dirty[m.source(h).idx()] = 1;
      }
  }
  for (int sweep = 0; sweep < p.smooth_sweeps; ++sweep) {
    // Each face's largest cosine and material aspect, computed once per sweep and only for the
    // faces of the vertices this sweep looks at (after the first sweep: the dirty ones).
    std::vector<double> face_cos(m.num_faces()), face_aspect(m.num_faces());
    std::vector<char> known(m.num_faces(), 0);
    const auto face_values = [&](FaceId f) {
      if (!known[f.idx()]) {
        face_cos[f.idx()] = face_max_cosine(cm, f);
        const auto vs = cm.face_vertices(f);
        face_aspect[f.idx()] = aspect_ratio(ev(cm.u(vs[0])), ev(cm.u(vs[1])), ev(cm.u(vs[2])));
        known[f.idx()] = 1;
      }
      return std::make_pair(face_cos[f.idx()], face_aspect[f.idx()]);
    };
    // Candidates: stars below aspect_min in material space first (by aspect), then stars with a
    // metric angle below below_deg (by angle), ties by index.
    std::vector<std::tuple<int, double, std::uint32_t>> cands;
    for (VertexId v : m.vertices()) {
      if (m.is_isolated(v) || cm.kept(v)) continue;
      if ((sweep > 0 || only) && !dirty[v.idx()]) continue;  // its star is as it was when its move failed
      double worst = -1, aspect = 1;  // the star's largest cosine and smallest aspect
      for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
        if (!m.is_border(h)) {
          const auto [c, a] = face_values(m.face(h));
          worst = std::max(worst, c);
          aspect = std::min(aspect, a);
        }
      if (aspect < aspect_floor(cm.sizing(v), aspect_min)) cands.emplace_back(0, aspect, v.idx());
      else if (worst > cos_below) cands.emplace_back(1, -worst, v.idx());
    }
    std::sort(cands.begin(), cands.end());
    std::vector<FaceId> active;
    long moved = 0;
    for (const auto& c : cands) {
      const VertexId v(std::get<2>(c));
      const Eigen::Vector3d x_old = ev(cm.x(v));
      if (!try_move(ops, v, p.smooth_backtracks)) continue;
      ++moved;
      st.world_displacement_max = std::max(st.world_displacement_max, (ev(cm.x(v)) - x_old).norm());
      for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
        if (!m.is_border(h)) active.push_back(m.face(h));
    }
    st.relocations += moved;
    if (moved == 0) break;
    std::sort(active.begin(), active.end());
    active.erase(std::unique(active.begin(), active.end()), active.end());
    st.flips += flip(ops, active, st.flip_caps);
    // The next sweep retries only vertices whose star changed: those of the faces around moved
    // vertices after the flips (a flip there changes only those faces' vertices' stars), and
    // their neighbours (whose star shares a moved vertex).
    dirty.assign(m.num_vertices(), 0);
    for (FaceId f : active)
      if (!m.is_removed(f))
        for (VertexId w : cm.face_vertices(f)) {
          dirty[w.idx()] = 1;
          for (HalfedgeId h : CGAL::halfedges_around_target(w, m)) dirty[m.source(h).idx()] = 1;
        }
  }
}

double collapse_min_angle(const MeshOperations& ops, HalfedgeId h) {
  if (ops.can_collapse(h) != OpStatus::Done) return -std::numeric_limits<double>::infinity();
  const core::ClothMesh& cm = ops.mesh();
  const Mesh& m = cm.mesh();
  const VertexId v0 = m.source(h), v1 = m.target(h);
  const FaceId fa = m.face(h), fb = m.face(m.opposite(h));
  double worst = -1;  // the largest cosine
  for (HalfedgeId g : CGAL::halfedges_around_target(v0, m)) {
    if (m.is_border(g) || m.face(g) == fa || m.face(g) == fb) continue;
    const auto vs = cm.face_vertices(m.face(g));
    std::array<VertexId, 3> ws;
    for (int c = 0; c < 3; ++c) ws[c] = vs[c] == v0 ? v1 : vs[c];
    const core::SizingTensor M = (cm.sizing(ws[0]) + cm.sizing(ws[1]) + cm.sizing(ws[2])) / 3;
    const std::array<bool, 3> skip = {forced_corner(m, ws[0]), forced_corner(m, ws[1]), forced_corner(m, ws[2])};
    worst = std::max(worst, metric_max_cosine(ev(cm.u(ws[0])), ev(cm.u(ws[1])), ev(cm.u(ws[2])), M, skip));
  }
  return std::acos(worst);
}

void collapse_worst(MeshOperations& ops, const ImproveParams& p, FlipLoop flip, ImproveStats& st) {
  if (!(p.collapse_below_deg > 0)) return;
  core::ClothMesh& cm = ops.mesh();
  Mesh& m = cm.mesh();
  const double cos_below = std::cos(p.collapse_below_deg * kDegree), below = p.collapse_below_deg * kDegree;
  const double aspect_min = ops.params().sizing.aspect_min;
  // A face is bad below the aspect floor in material space or below the angle in the metric.
  const auto low_aspect = [&](FaceId f) {
    const auto vs = cm.face_vertices(f);
    const core::SizingTensor M = (cm.sizing(vs[0]) + cm.sizing(vs[1]) + cm.sizing(vs[2])) / 3;
    return aspect_ratio(ev(cm.u(vs[0])), ev(cm.u(vs[1])), ev(cm.u(vs[2]))) < aspect_floor(M, aspect_min);
  };
  for (int sweep = 0; sweep < p.collapse_sweeps; ++sweep) {
    // Below the aspect floor first, then by angle, worst first; ties by index.
    std::vector<std::tuple<int, double, std::uint32_t>> bad;
    for (FaceId f : m.faces()) {
      const double c = face_max_cosine(cm, f);
      if (low_aspect(f)) bad.emplace_back(0, -c, f.idx());
      else if (c > cos_below) bad.emplace_back(1, -c, f.idx());
    }
    std::sort(bad.begin(), bad.end());
    long collapsed = 0;
    for (const auto& [group, neg_cos, fi] : bad) {
      const FaceId f(fi);
      if (m.is_removed(f)) continue;
      const bool aspect_bad = low_aspect(f);
      if (!aspect_bad && !(face_max_cosine(cm, f) > cos_below)) continue;  // fixed meanwhile
      // Of the six collapses of f's edges that are legal (can_collapse refuses new triangles
      // below aspect_min, so a legal one removes a face below the aspect floor), the one whose
      // faces around the removed vertex end up with the largest smallest angle. It must beat the
      // angle there now by the minimum gain, or, for a face below the aspect floor, not fall
      // below min(that angle, collapse_below_deg). Ties: the first in halfedge order.
      HalfedgeId best = Mesh::null_halfedge(), h = m.halfedge(f);
      double best_after = -std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k, h = m.next(h))
        for (HalfedgeId g : {h, m.opposite(h)}) {
          const double after = collapse_min_angle(ops, g);
          if (!(after > best_after)) continue;
          double before = -1;
          for (HalfedgeId r : CGAL::halfedges_around_target(m.source(g), m))
            if (!m.is_border(r)) before = std::max(before, face_max_cosine(cm, m.face(r)));
          const double now = std::acos(before);
          if (aspect_bad ? after >= std::min(now, below) : after - now > p.smooth_min_gain_deg * kDegree) {
            best = g;
            best_after = after;
          }
        }
      if (best == Mesh::null_halfedge()) continue;
      const CollapseResult r = ops.collapse(best);
      if (r.status != OpStatus::Done) continue;
      ++collapsed;
      std::vector<FaceId> around;
      for (HalfedgeId q : CGAL::halfedges_around_target(r.survivor, m))
        if (!m.is_border(q)) around.push_back(m.face(q));
      st.flips += flip(ops, around, st.flip_caps);
    }
    st.worst_collapses += collapsed;
    if (collapsed == 0) break;
  }
}

double swap_gain(const MeshOperations& ops, EdgeId e) {
  if (ops.can_flip(e) != OpStatus::Done) return -std::numeric_limits<double>::infinity();
  const core::ClothMesh& cm = ops.mesh();
  const Mesh& m = cm.mesh();
  const HalfedgeId h = m.halfedge(e);
  const VertexId i = m.source(h), j = m.target(h), k = m.target(m.next(h)), l = m.target(m.next(m.opposite(h)));
  const Eigen::Vector2d ui = ev(cm.u(i)), uj = ev(cm.u(j)), uk = ev(cm.u(k)), ul = ev(cm.u(l));
  const core::SizingTensor &Mi = cm.sizing(i), &Mj = cm.sizing(j), &Mk = cm.sizing(k), &Ml = cm.sizing(l);
  // Before: (i, j, k) and (j, i, l); after: (k, l, j) and (l, k, i) (MeshOperations::flip).
  const double before = std::acos(std::max(metric_max_cosine(ui, uj, uk, (Mi + Mj + Mk) / 3),
                                           metric_max_cosine(uj, ui, ul, (Mj + Mi + Ml) / 3)));
  const double after = std::acos(std::max(metric_max_cosine(uk, ul, uj, (Mk + Ml + Mj) / 3),
                                          metric_max_cosine(ul, uk, ui, (Ml + Mk + Mi) / 3)));
  // A swap may not create a triangle below the aspect floor (aspect_floor) in material space
  // unless the pair had a worse one, and then may not make the worst worse.
  const double aspect_before = std::min(aspect_ratio(ui, uj, uk), aspect_ratio(uj, ui, ul));
  const double aspect_after = std::min(aspect_ratio(uk, ul, uj), aspect_ratio(ul, uk, ui));
  const double floor = aspect_floor((Mi + Mj + Mk + Ml) / 4, ops.params().sizing.aspect_min);
  if (aspect_after < std::min(aspect_before, floor))
    return -std::numeric_limits<double>::infinity();
  return after - before;
}

void quality_swaps(MeshOperations& ops, const ImproveParams& p, ImproveStats& st) {
  Mesh& m = ops.mesh().mesh();
  const double min_gain = p.swap_min_gain_deg * kDegree;
  std::vector<char> used;
  for (int sweep = 0; sweep < p.swap_sweeps; ++sweep) {
    std::vector<std::tuple<double, std::uint32_t, std::uint32_t>> cands;
    for (EdgeId e : m.edges()) {
      if (m.is_border(e)) continue;
      const double g = swap_gain(ops, e);
      if (!(g > min_gain)) continue;
      const std::uint32_t a = m.vertex(e, 0).idx(), b = m.vertex(e, 1).idx();
      cands.emplace_back(-g, std::min(a, b), std::max(a, b));
    }
    std::sort(cands.begin(), cands.end());
    used.assign(m.num_faces(), 0);
    long swapped = 0;
    for (const auto& [neg_gain, a, b] : cands) {
      const HalfedgeId h = m.halfedge(VertexId(a), VertexId(b));
      if (h == Mesh::null_halfedge()) continue;
      const FaceId f0 = m.face(h), f1 = m.face(m.opposite(h));
      if (used[f0.idx()] || used[f1.idx()]) continue;
      if (ops.flip(m.edge(h)) != OpStatus::Done) continue;
      used[f0.idx()] = used[f1.idx()] = 1;
      ++swapped;
    }
    st.quality_swaps += swapped;
    if (swapped == 0) break;
  }
}

}  // namespace loom::remesh
