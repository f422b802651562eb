// The operations layer: split, flip, collapse with exact legality tests (METHOD.md §3).
#include "loom/remesh/operations.hpp"

#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <iterator>
#include <limits>
#include <vector>

#include "eigen_points.hpp"
#include "world_gap.hpp"

namespace loom::remesh {

using core::EdgeId;
using core::FaceId;
using core::HalfedgeId;
using core::Mesh;
using core::Point2;
using core::Point3;
using core::Vector3;
using core::VertexId;

const char* to_string(OpStatus s) {
  switch (s) {
    case OpStatus::Done: return "done";
    case OpStatus::BoundaryEdge: return "boundary_edge";
    case OpStatus::DuplicateEdge: return "duplicate_edge";
    case OpStatus::Inverted: return "inverted";
    case OpStatus::Pinned: return "pinned";
    case OpStatus::BoundaryVertex: return "boundary_vertex";
    case OpStatus::BoundaryCorner: return "boundary_corner";
    case OpStatus::LinkCondition: return "link_condition";
    case OpStatus::LowAspect: return "low_aspect";
    case OpStatus::EdgeTooLong: return "edge_too_long";
    case OpStatus::Removed: return "removed";
    case OpStatus::NoImprovement: return "no_improvement";
    case OpStatus::OutsideStar: return "outside_star";
    case OpStatus::WorldDeviation: return "world_deviation";
    case OpStatus::StrainChange: return "strain_change";
    case OpStatus::Seam: return "seam";
  }
  return "unknown";
}

namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool on_boundary(const Mesh& m, VertexId v) {
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
    if (m.is_border(h) || m.is_border(m.opposite(h))) return true;
  return false;
}

// Lumped mass of v with unit density: one third of each incident face's material area.
double lumped_mass(const core::ClothMesh& cm, VertexId v) {
  const Mesh& m = cm.mesh();
  double mass = 0;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
    if (!m.is_border(h)) mass += cm.material_area(m.face(h)) / 3;
  return mass;
}

// Surface_mesh's convention: a boundary vertex's halfedge is its incoming border halfedge
// (is_border(v, false) and the invariant checker rely on it). Euler::split_edge and
// Euler::collapse_edge do not always keep it, so every operation restores it around v.
void keep_border_halfedge(Mesh& m, VertexId v) {
  if (m.is_removed(v) || m.is_isolated(v)) return;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m))
    if (m.is_border(h)) {
      m.set_halfedge(v, h);
      return;
    }
}

void keep_border_halfedges_around(Mesh& m, VertexId v) {
  keep_border_halfedge(m, v);
  std::vector<VertexId> ring;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m)) ring.push_back(m.source(h));
  for (VertexId w : ring) keep_border_halfedge(m, w);
}

}  // namespace

double aspect_ratio(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  double A = 0.5 * cross(b - a, c - a);
  double P = (b - a).norm() + (c - b).norm() + (a - c).norm();
  return P > 0 ? 12 * std::sqrt(3.0) * A / (P * P) : 0.0;  // METHOD.md §3/§8, aspect 12√3A/P²
}

MeshOperations::MeshOperations(core::ClothMesh& mesh, const RemeshParams& params, AttributeTransfer transfer)
    : mesh_(mesh), params_(params), transfer_(std::move(transfer)) {}

double MeshOperations::edge_size(VertexId a, VertexId b) const {
  Eigen::Vector2d d = ev(mesh_.u(a)) - ev(mesh_.u(b));
  core::SizingTensor M = 0.5 * (mesh_.sizing(a) + mesh_.sizing(b));
  return std::sqrt(std::max(0.0, d.dot(M * d)));  // METHOD.md §2, edge size
}

double MeshOperations::edge_size(HalfedgeId h) const {
  const Mesh& m = mesh_.mesh();
  return edge_size(m.source(h), m.target(h));
}

HalfedgeId MeshOperations::sewn_partner(EdgeId e) const {
  const Mesh& m = mesh_.mesh();
  if (m.is_removed(e) || !m.is_border(e)) return HalfedgeId();
  HalfedgeId h = m.halfedge(e);
  if (m.is_border(h)) h = m.opposite(h);
  return mesh_.seam(h) ? mesh_.seam_partner(h) : HalfedgeId();
}

SplitResult MeshOperations::split(EdgeId e) {
  Mesh& m = mesh_.mesh();
  if (m.is_removed(e)) return {OpStatus::Removed, {}, {}};
  const HalfedgeId partner = sewn_partner(e);
  if (partner == HalfedgeId()) return split_one(e, false);
  const EdgeId pe = m.edge(partner);
  // Both halves of the seam, or neither.
  const OpStatus first = split_one(e, true).status, second = split_one(pe, true).status;
  if (first != OpStatus::Done) return {first, {}, {}};
  if (second != OpStatus::Done) return {second, {}, {}};
  SplitResult r = split_one(e, false);
  const SplitResult q = split_one(pe, false);
  // One world point: the partner's midpoint of the same two world points, copied exactly.
  mesh_.x(q.vertex) = mesh_.x(r.vertex);
  mesh_.x0(q.vertex) = mesh_.x0(r.vertex);
  mesh_.velocity(q.vertex) = mesh_.velocity(r.vertex);
  const int node = mesh_.new_node();
  for (VertexId w : {r.vertex, q.vertex}) {
    mesh_.set_node(w, node);
    for (HalfedgeId g : CGAL::halfedges_around_target(w, m))  // w's two boundary edges: the halves
      if (m.is_border(m.opposite(g))) mesh_.set_seam(g, true);
      else if (m.is_border(g)) mesh_.set_seam(m.opposite(g), true);
  }
  r.partner = q.vertex;
  return r;
}

SplitResult MeshOperations::split_one(EdgeId e, bool check_only) {
  Mesh& m = mesh_.mesh();
  if (m.is_removed(e)) return {OpStatus::Removed, {}, {}};
  HalfedgeId h = m.halfedge(e);
  const VertexId a = m.source(h), b = m.target(h);
  const FaceId fh = m.face(h), fo = m.face(m.opposite(h));
  const core::SizingTensor sh = fh == Mesh::null_face() ? core::SizingTensor::Zero() : mesh_.face_sizing(fh);
  const core::SizingTensor so = fo == Mesh::null_face() ? core::SizingTensor::Zero() : mesh_.face_sizing(fo);

  // The rounded midpoint can fall off the segment: with a nearly flat neighbour that could
  // invert a new triangle, so every new triangle is checked exactly before anything changes.
  const Point2 ua = mesh_.u(a), ub = mesh_.u(b);
  const Point2 uw((ua.x() + ub.x()) / 2, (ua.y() + ub.y()) / 2);
  if (fh != Mesh::null_face()) {
    const Point2& uk = mesh_.u(m.target(m.next(h)));
    if (CGAL::orientation(ua, uw, uk) != CGAL::POSITIVE || CGAL::orientation(uw, ub, uk) != CGAL::POSITIVE)
      return {OpStatus::Inverted, {}, {}};
  }
  if (fo != Mesh::null_face()) {
    const Point2& ul = mesh_.u(m.target(m.next(m.opposite(h))));
    if (CGAL::orientation(ub, uw, ul) != CGAL::POSITIVE || CGAL::orientation(uw, ua, ul) != CGAL::POSITIVE)
      return {OpStatus::Inverted, {}, {}};
  }
  if (check_only) return {OpStatus::Done, {}, {}};
  // CGAL 5.5 leaves the new vertex's point uninitialised and both faces as quads: set the
  // point and every attribute at once, then split each quad.
  HalfedgeId hnew = CGAL::Euler::split_edge(h, m);  // hnew: a -> w, h: w -> b
  VertexId w = m.target(hnew);
  mesh_.u(w) = uw;
  mesh_.x(w) = CGAL::midpoint(mesh_.x(a), mesh_.x(b));
  mesh_.x0(w) = CGAL::midpoint(mesh_.x0(a), mesh_.x0(b));
  mesh_.velocity(w) = (mesh_.velocity(a) + mesh_.velocity(b)) / 2;
  mesh_.set_pinned(w, false);
  mesh_.set_preserved(w, false);
  if (w.idx() < strain_drift_.size()) strain_drift_[w.idx()] = 0.0;  // a reused index starts uncharged
  mesh_.sizing(w) = transfer_.metric ? transfer_.metric(ev(mesh_.u(w)))
                                     : core::SizingTensor(0.5 * (mesh_.sizing(a) + mesh_.sizing(b)));

  const HalfedgeId sides[2] = {hnew, m.opposite(h)};
  const core::SizingTensor parent[2] = {sh, so};
  for (int s = 0; s < 2; ++s) {
    HalfedgeId q = sides[s];
    if (m.is_border(q)) continue;
    HalfedgeId diag = CGAL::Euler::split_face(q, m.next(m.next(q)), m);
    mesh_.face_sizing(m.face(diag)) = parent[s];
    mesh_.face_sizing(m.face(m.opposite(diag))) = parent[s];
  }
  keep_border_halfedges_around(m, w);
  return {OpStatus::Done, w, {}};
}

bool MeshOperations::should_flip(EdgeId e) const {
  const Mesh& m = mesh_.mesh();
  if (m.is_removed(e) || m.is_border(e)) return false;
  HalfedgeId h = m.halfedge(e);
  // Face of h runs i -> j -> k counter-clockwise; l is across the edge.
  VertexId i = m.source(h), j = m.target(h), k = m.target(m.next(h)),
           l = m.target(m.next(m.opposite(h)));
  Eigen::Vector2d ui = ev(mesh_.u(i)), uj = ev(mesh_.u(j)), uk = ev(mesh_.u(k)), ul = ev(mesh_.u(l));
  core::SizingTensor M = (mesh_.sizing(i) + mesh_.sizing(j) + mesh_.sizing(k) + mesh_.sizing(l)) / 4;
  Eigen::Vector2d a = uj - ul, b = ui - ul, c = ui - uk, d = uj - uk;
  double ab = cross(a, b), cd = cross(c, d);
  // METHOD.md §3, anisotropic Delaunay flip criterion with hysteresis ε.
  return ab * c.dot(M * d) + a.dot(M * b) * cd < -params_.edge_flip_threshold * (ab + cd);
}

OpStatus MeshOperations::can_flip(EdgeId e) const {
  const Mesh& m = mesh_.mesh();
  if (m.is_removed(e)) return OpStatus::Removed;
  if (m.is_border(e)) return OpStatus::BoundaryEdge;
  HalfedgeId h = m.halfedge(e);
  VertexId i = m.source(h), j = m.target(h), k = m.target(m.next(h)),
           l = m.target(m.next(m.opposite(h)));
  if (k == l || m.halfedge(k, l) != Mesh::null_halfedge()) return OpStatus::DuplicateEdge;
  // New triangles (k, l, j) and (l, k, i), exact orientation in u.
  if (CGAL::orientation(mesh_.u(k), mesh_.u(l), mesh_.u(j)) != CGAL::POSITIVE ||
      CGAL::orientation(mesh_.u(l), mesh_.u(k), mesh_.u(i)) != CGAL::POSITIVE)
    return OpStatus::Inverted;
  // The new diagonal's size is edge_size(k, l) after the flip too (vertex tensors do not change).
  // Guarded, a flip never turns a valid edge (size <= 1) into an invalid one, so once every edge
  // is <= 1 flips keep it so (the remesher's postcondition, remesher.hpp). An invalid edge may
  // still flip (the split loop splits whatever it becomes).
  if (flip_size_guard_ && edge_size(i, j) <= 1 && edge_size(k, l) > 1) return OpStatus::EdgeTooLong;
  if (flip_world_deviation(e) > params_.flip_max_world_deviation) return OpStatus::WorldDeviation;
  return OpStatus::Done;
}

double MeshOperations::flip_world_deviation(EdgeId e) const {
  const Mesh& m = mesh_.mesh();
  const HalfedgeId h = m.halfedge(e);
  const VertexId i = m.source(h), j = m.target(h), k = m.target(m.next(h)), l = m.target(m.next(m.opposite(h)));
  // u_i + t (u_j - u_i) = u_k + s (u_l - u_k); the caller has checked that the quad is convex.
  const Eigen::Vector2d ui = ev(mesh_.u(i)), uj = ev(mesh_.u(j)), uk = ev(mesh_.u(k)), ul = ev(mesh_.u(l));
  const Eigen::Vector2d a = uj - ui, b = uk - ul, r = uk - ui;
  const double det = a.x() * b.y() - a.y() * b.x();  // nonzero: the diagonals cross
  if (det == 0) return 0.0;
  const Eigen::Vector2d ts((r.x() * b.y() - r.y() * b.x()) / det, (a.x() * r.y() - a.y() * r.x()) / det);
  const Eigen::Vector3d xi = ev(mesh_.x(i)), xj = ev(mesh_.x(j)), xk = ev(mesh_.x(k)), xl = ev(mesh_.x(l));
  const double deviation = ((xi + ts[0] * (xj - xi)) - (xk + ts[1] * (xl - xk))).norm();
  const double side = ((xk - xi).norm() + (xj - xk).norm() + (xl - xj).norm() + (xi - xl).norm()) / 4;
  return side > 0 ? deviation / side : 0.0;
}

OpStatus MeshOperations::flip(EdgeId e) {
  OpStatus s = can_flip(e);
  world_refused_flips_ += s == OpStatus::WorldDeviation;
  if (s != OpStatus::Done) return s;
  Mesh& m = mesh_.mesh();
  HalfedgeId h = m.halfedge(e);
  FaceId f0 = m.face(h), f1 = m.face(m.opposite(h));
  core::SizingTensor mean = 0.5 * (mesh_.face_sizing(f0) + mesh_.face_sizing(f1));
  const VertexId i = m.source(h), j = m.target(h);
  CGAL::Euler::flip_edge(h, m);
  keep_border_halfedge(m, i);
  keep_border_halfedge(m, j);
  mesh_.face_sizing(f0) = mean;
  mesh_.face_sizing(f1) = mean;
  return OpStatus::Done;
}

OpStatus MeshOperations::can_collapse_one(HalfedgeId h) const {
  const Mesh& m = mesh_.mesh();
  if (m.is_removed(h)) return OpStatus::Removed;
  const VertexId v0 = m.source(h), v1 = m.target(h);
  // Kept: a handle's vertex, or a corner of the reference boundary (core::make_reference marks
  // them), whatever its neighbours are now.
  if (mesh_.kept(v0)) return OpStatus::Pinned;
  if (on_boundary(m, v0)) {
    if (!m.is_border(m.edge(h))) return OpStatus::BoundaryVertex;
    // v0 may go only where the boundary is straight: its two boundary neighbours and v0
    // collinear (exact), so the boundary polyline keeps its shape. This alone does not protect
    // a corner of the reference: split midpoints are rounded, and can be exactly collinear with a
    // vertex whose original neighbours were not (the flag above does).
    HalfedgeId b = m.is_border(h) ? h : m.opposite(h);  // border halfedge along the edge
    VertexId p = m.source(b) == v0 ? m.source(m.prev(b)) : m.target(m.next(b));
    if (CGAL::orientation(mesh_.u(p), mesh_.u(v0), mesh_.u(v1)) != CGAL::COLLINEAR)
      return OpStatus::BoundaryCorner;
  }
  if (!CGAL::Euler::does_satisfy_link_condition(m.edge(h), m)) return OpStatus::LinkCondition;

  const FaceId fa = m.face(h), fb = m.face(m.opposite(h));
  const VertexId k = m.is_border(h) ? Mesh::null_vertex() : m.target(m.next(h));
  const VertexId l = m.is_border(m.opposite(h)) ? Mesh::null_vertex() : m.target(m.next(m.opposite(h)));
  const double limit = 1 - params_.collapse_hysteresis;
  OpStatus worst = OpStatus::Done;
  for (HalfedgeId g : CGAL::halfedges_around_target(v0, m)) {
    // Every face around v0 but the two on the edge survives with v0 replaced by v1.
    VertexId w = m.source(g);
    if (w != v1 && w != k && w != l && edge_size(v1, w) > limit) worst = OpStatus::EdgeTooLong;
    if (m.is_border(g)) continue;
    FaceId f = m.face(g);
    if (f == fa || f == fb) continue;
    auto vs = mesh_.face_vertices(f);
    std::array<Point2, 3> us;
    for (int c = 0; c < 3; ++c) us[c] = mesh_.u(vs[c] == v0 ? v1 : vs[c]);
    if (CGAL::orientation(us[0], us[1], us[2]) != CGAL::POSITIVE) return OpStatus::Inverted;
    if (aspect_ratio(ev(us[0]), ev(us[1]), ev(us[2])) < params_.sizing.aspect_min) worst = OpStatus::LowAspect;
  }
  if (worst == OpStatus::Done && collapse_world_deviation(h) > params_.collapse_max_world_deviation)
    return OpStatus::WorldDeviation;
  return worst;
}

double MeshOperations::collapse_world_deviation(HalfedgeId h) const {
  const Mesh& m = mesh_.mesh();
  const VertexId v0 = m.source(h), v1 = m.target(h);
  const StarPoint old_centre{ev(mesh_.u(v0)), ev(mesh_.x(v0))}, new_centre{ev(mesh_.u(v1)), ev(mesh_.x(v1))};
  // The faces around v0 that survive, with v0 replaced by v1 (the new star), and v0's link
  // without v1 (the spoke v0-v1 runs along the line from u0 to u1 and meets no new spoke).
  std::vector<StarTriangle> next;
  std::vector<StarPoint> link;
  double spokes = 0;
  int degree = 0;
  for (HalfedgeId g : CGAL::halfedges_around_target(v0, m)) {
    const VertexId w = m.source(g);
    spokes += (ev(mesh_.x(w)) - old_centre.x).norm();
    ++degree;
    if (w != v1) link.push_back({ev(mesh_.u(w)), ev(mesh_.x(w))});
    if (m.is_border(g)) continue;
    const auto vs = mesh_.face_vertices(m.face(g));
    if (vs[0] == v1 || vs[1] == v1 || vs[2] == v1) continue;
    StarTriangle t;
    for (int c = 0; c < 3; ++c) {
      const VertexId a = vs[c] == v0 ? v1 : vs[c];
      t.p[c] = {ev(mesh_.u(a)), ev(mesh_.x(a))};
    }
    next.push_back(t);
  }
  if (degree == 0 || !(spokes > 0)) return 0.0;
  return star_replacement_gap(old_centre, new_centre, link, next) / (spokes / degree);
}

bool MeshOperations::collapse_sizes_ok(HalfedgeId h) const {
  const Mesh& m = mesh_.mesh();
  if (m.is_removed(h)) return false;
  const VertexId v0 = m.source(h), v1 = m.target(h);
  const VertexId k = m.is_border(h) ? Mesh::null_vertex() : m.target(m.next(h));
  const VertexId l = m.is_border(m.opposite(h)) ? Mesh::null_vertex() : m.target(m.next(m.opposite(h)));
  const double limit = 1 - params_.collapse_hysteresis;
  for (HalfedgeId g : CGAL::halfedges_around_target(v0, m)) {
    const VertexId w = m.source(g);
    if (w != v1 && w != k && w != l && edge_size(v1, w) > limit) return false;
  }
  return true;
}

HalfedgeId MeshOperations::seam_collapse_partner(HalfedgeId h) const {
  const Mesh& m = mesh_.mesh();
  const VertexId v0 = m.source(h), v1 = m.target(h);
  const int n0 = mesh_.node(v0), n1 = mesh_.node(v1);
  if (n0 < 0 || n1 < 0 || !m.is_border(m.edge(h))) return HalfedgeId();
  const HalfedgeId face_side = m.is_border(h) ? m.opposite(h) : h;
  if (!mesh_.seam(face_side) || mesh_.node_vertices(n0).size() != 2) return HalfedgeId();
  const HalfedgeId p = mesh_.seam_partner(face_side);
  if (p == HalfedgeId()) return HalfedgeId();
  const HalfedgeId g = mesh_.node(m.source(p)) == n0 ? p : m.opposite(p);  // v0' -> v1'
  if (mesh_.node(m.source(g)) != n0 || mesh_.node(m.target(g)) != n1) return HalfedgeId();
  return g;
}

OpStatus MeshOperations::can_collapse(HalfedgeId h) const {
  const Mesh& m = mesh_.mesh();
  if (m.is_removed(h)) return OpStatus::Removed;
  if (mesh_.node(m.source(h)) < 0) return can_collapse_one(h);
  // A seam vertex goes only along its seam, with its partner on the other side: both collapses
  // legal, and their stars apart so that one cannot change the other's legality.
  if (mesh_.kept(m.source(h))) return OpStatus::Pinned;
  const HalfedgeId g = seam_collapse_partner(h);
  if (g == HalfedgeId()) return OpStatus::Seam;
  std::vector<VertexId> ring0, ring1;
  for (const auto& [v, ring] : {std::pair{m.source(h), &ring0}, std::pair{m.source(g), &ring1}}) {
    ring->push_back(v);
    for (HalfedgeId k : CGAL::halfedges_around_target(v, m)) ring->push_back(m.source(k));
    std::sort(ring->begin(), ring->end());
  }
  std::vector<VertexId> common;
  std::set_intersection(ring0.begin(), ring0.end(), ring1.begin(), ring1.end(), std::back_inserter(common));
  if (!common.empty()) return OpStatus::Seam;
  const OpStatus a = can_collapse_one(h);
  return a != OpStatus::Done ? a : can_collapse_one(g);
}

CollapseResult MeshOperations::collapse(HalfedgeId h) {
  OpStatus s = can_collapse(h);
  world_refused_collapses_ += s == OpStatus::WorldDeviation;
  if (s != OpStatus::Done) return {s, {}, {}};
  const Mesh& m = mesh_.mesh();
  if (mesh_.node(m.source(h)) < 0) return {OpStatus::Done, collapse_one(h), {}};
  const HalfedgeId g = seam_collapse_partner(h);
  const VertexId v0 = m.source(h), w0 = m.source(g);
  mesh_.set_node(v0, -1);  // the node index must not list removed vertices
  mesh_.set_node(w0, -1);
  const VertexId r = collapse_one(h);
  const VertexId q = collapse_one(g);
  return {OpStatus::Done, r, q};
}

VertexId MeshOperations::collapse_one(HalfedgeId h) {
  Mesh& m = mesh_.mesh();
  const VertexId v0 = m.source(h), v1 = m.target(h);
  const Point2 u1 = mesh_.u(v1);
  const Point3 x1 = mesh_.x(v1), x01 = mesh_.x0(v1);
  const Vector3 vel1 = mesh_.velocity(v1);
  const bool pin1 = mesh_.pinned(v1), keep1 = mesh_.preserved(v1);
  const core::SizingTensor M1 = mesh_.sizing(v1);

  // Momentum before, over v0 and its neighbours (faces elsewhere do not change).
  std::vector<VertexId> ring;
  Eigen::Vector3d momentum_before = Eigen::Vector3d::Zero();
  if (transfer_.conserve_momentum) {
    momentum_before += lumped_mass(mesh_, v0) * ev(mesh_.velocity(v0));
    for (HalfedgeId g : CGAL::halfedges_around_target(v0, m)) {
      VertexId w = m.source(g);
      momentum_before += lumped_mass(mesh_, w) * ev(mesh_.velocity(w));
      if (w != v1) ring.push_back(w);
    }
  }

  // Sewn edges of the faces around v0 (v0 itself on one only when it goes along its seam): the
  // collapse may merge one of them with an edge of a removed face, keeping the other's
  // halfedges, and v0's become v1's. They are sewn again afterwards, v0 read as v1.
  std::vector<std::pair<VertexId, VertexId>> sewn;
  if (mesh_.has_seams())
    for (HalfedgeId g : CGAL::halfedges_around_target(v0, m)) {
      if (m.is_border(g)) continue;
      for (HalfedgeId f : CGAL::halfedges_around_face(g, m))
        if (mesh_.seam(f)) {
          const VertexId a = m.source(f) == v0 ? v1 : m.source(f), b = m.target(f) == v0 ? v1 : m.target(f);
          if (a != b) sewn.emplace_back(a, b);
        }
    }
  VertexId r = CGAL::Euler::collapse_edge(m.edge(h), m);
  keep_border_halfedges_around(m, r);
  for (const auto& [a, b] : sewn) {
    const auto [g, found] = CGAL::halfedge(a == v1 ? r : a, b == v1 ? r : b, m);
    if (found && !m.is_border(g)) mesh_.set_seam(g, true);
  }
  mesh_.u(r) = u1;
  mesh_.x(r) = x1;
  mesh_.x0(r) = x01;
  mesh_.velocity(r) = vel1;
  mesh_.set_pinned(r, pin1);
  mesh_.set_preserved(r, keep1);
  mesh_.sizing(r) = M1;

  if (transfer_.conserve_momentum) {
    ring.push_back(r);
    Eigen::Vector3d momentum_after = Eigen::Vector3d::Zero();
    double mass = 0;
    for (VertexId w : ring) {
      double mw = lumped_mass(mesh_, w);
      momentum_after += mw * ev(mesh_.velocity(w));
      mass += mw;
    }
    if (mass > 0) {
      Eigen::Vector3d dv = (momentum_before - momentum_after) / mass;
      for (VertexId w : ring) mesh_.velocity(w) = mesh_.velocity(w) + Vector3(dv.x(), dv.y(), dv.z());
      // A world node has one velocity: the other sides of the ring's seam vertices follow.
      for (VertexId w : ring)
        if (mesh_.node(w) >= 0)
          for (VertexId o : mesh_.node_vertices(mesh_.node(w))) mesh_.velocity(o) = mesh_.velocity(w);
    }
  }
  return r;
}

double aspect_floor(const core::SizingTensor& M, double aspect_min) {
  const double tr = M.trace(), det = M.determinant();
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double hi = tr / 2 + disc, lo = tr / 2 - disc;
  if (!(hi > 0) || !(lo > 0)) return 0;
  // sqrt(λmin/λmax) >= aspect_min, with a relative tolerance for tensors clamped to the bound.
  return std::sqrt(lo / hi) >= aspect_min * (1 - 1e-9) ? aspect_min : 0.0;
}

double metric_max_cosine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                         const core::SizingTensor& M, const std::array<bool, 3>& skip) {
  const Eigen::Vector2d p[3] = {a, b, c};
  double worst = -1;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
    const double n1 = std::sqrt(std::max(0.0, e1.dot(M * e1))), n2 = std::sqrt(std::max(0.0, e2.dot(M * e2)));
    if (n1 == 0 || n2 == 0) return 1;
    if (!skip[k]) worst = std::max(worst, std::clamp(e1.dot(M * e2) / (n1 * n2), -1.0, 1.0));
  }
  return worst;
}

double metric_max_cosine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                         const core::SizingTensor& M) {
  return metric_max_cosine(a, b, c, M, {false, false, false});
}

bool forced_corner(const core::Mesh& m, VertexId v) {
  // A boundary vertex of degree 2 has one triangle: its angle is the boundary's own.
  int degree = 0;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m)) {
    (void)h;
    if (++degree > 2) return false;
  }
  return degree == 2 && m.is_border(m.halfedge(v));
}

double metric_min_angle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const core::SizingTensor& M) {
  return std::acos(metric_max_cosine(a, b, c, M));
}

namespace {

constexpr double kCosineMargin = 1e-13;  // numerical tie tolerance, not a method threshold

}  // namespace

double MeshOperations::star_mean_edge(VertexId v) const {
  const Mesh& m = mesh_.mesh();
  double sum = 0;
  int n = 0;
  for (HalfedgeId h : CGAL::halfedges_around_target(v, m)) {
    sum += (ev(mesh_.x(m.source(h))) - ev(mesh_.x(v))).norm();
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

double MeshOperations::star_world_deviation(VertexId v, const Eigen::Vector2d& u_new, const Eigen::Vector3d& x_new) const {
  const Mesh& m = mesh_.mesh();
  const StarPoint old_centre{ev(mesh_.u(v)), ev(mesh_.x(v))}, new_centre{u_new, x_new};
  std::vector<StarPoint> link;
  std::vector<StarTriangle> next;
  for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
    const VertexId w = m.source(g);
    link.push_back({ev(mesh_.u(w)), ev(mesh_.x(w))});
    if (m.is_border(g)) continue;
    const auto vs = mesh_.face_vertices(m.face(g));
    StarTriangle t;
    for (int c = 0; c < 3; ++c) t.p[c] = vs[c] == v ? new_centre : StarPoint{ev(mesh_.u(vs[c])), ev(mesh_.x(vs[c]))};
    next.push_back(t);
  }
  return star_replacement_gap(old_centre, new_centre, link, next);
}

double MeshOperations::strain_drift(VertexId v) const {
  return v.idx() < strain_drift_.size() ? strain_drift_[v.idx()] : 0.0;
}

std::pair<double, double> MeshOperations::star_stretch_range(VertexId v) const {
  return star_stretch_range(v, ev(mesh_.u(v)), ev(mesh_.x(v)));
}

std::pair<double, double> MeshOperations::star_stretch_range(VertexId v, const Eigen::Vector2d& u,
                                                             const Eigen::Vector3d& x) const {
  const Mesh& m = mesh_.mesh();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
    if (m.is_border(g)) continue;
    const auto vs = mesh_.face_vertices(m.face(g));
    StarPoint p[3];
    for (int c = 0; c < 3; ++c) p[c] = vs[c] == v ? StarPoint{u, x} : StarPoint{ev(mesh_.u(vs[c])), ev(mesh_.x(vs[c]))};
    const auto [a, b] = principal_stretches(p);
    if (!(a == a) || !(b == b)) return {a, b};  // NaN: every comparison with the range fails
    lo = std::min(lo, a);
    hi = std::max(hi, b);
  }
  return {lo, hi};
}

OpStatus MeshOperations::relocate(VertexId v, const Eigen::Vector2d& requested) {
  Mesh& m = mesh_.mesh();
  if (m.is_removed(v)) return OpStatus::Removed;
  if (mesh_.kept(v)) return OpStatus::Pinned;
  if (mesh_.node(v) >= 0) return OpStatus::Seam;
  Eigen::Vector2d target = requested;
  if (!target.allFinite()) return OpStatus::OutsideStar;
  if (on_boundary(m, v)) {
    // Along the boundary only: v's two boundary neighbours a, b and v exactly collinear (else v
    // is a corner), and the target projected onto the segment a-b, strictly inside it, so the
    // boundary polyline keeps its shape (up to the rounding of the projection).
    HalfedgeId in = Mesh::null_halfedge();
    for (HalfedgeId g : CGAL::halfedges_around_target(v, m))
      if (m.is_border(g)) in = g;
    const VertexId a = m.source(in), b = m.target(m.next(in));
    if (CGAL::orientation(mesh_.u(a), mesh_.u(v), mesh_.u(b)) != CGAL::COLLINEAR) return OpStatus::BoundaryCorner;
    const Eigen::Vector2d ua = ev(mesh_.u(a)), d = ev(mesh_.u(b)) - ua;
    const double t = (target - ua).dot(d) / d.squaredNorm();
    if (!(t > 0 && t < 1)) return OpStatus::OutsideStar;
    target = ua + t * d;
  }
  const Point2 unew(target.x(), target.y());
  if (unew == mesh_.u(v)) return OpStatus::NoImprovement;
  // Every face (v, p, q) around v stays positive (exact); `home` is the old face whose corner at
  // v contains the target, where the attributes are interpolated.
  FaceId home = Mesh::null_face();
  for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
    if (m.is_border(g)) continue;
    const VertexId p = m.target(m.next(g)), q = m.source(g);  // g ends at v, next(g) leaves it
    const Point2 &up = mesh_.u(p), &uq = mesh_.u(q);
    if (CGAL::orientation(unew, up, uq) != CGAL::POSITIVE) return OpStatus::Inverted;
    if (home == Mesh::null_face() && CGAL::orientation(mesh_.u(v), up, unew) != CGAL::NEGATIVE &&
        CGAL::orientation(mesh_.u(v), unew, uq) != CGAL::NEGATIVE)
      home = m.face(g);
  }
  if (home == Mesh::null_face()) return OpStatus::OutsideStar;
  // Barycentric weights of the target in the home face (all >= 0: it lies in the face).
  const auto vs = mesh_.face_vertices(home);
  const Eigen::Vector2d a = ev(mesh_.u(vs[0])), b = ev(mesh_.u(vs[1])), c = ev(mesh_.u(vs[2]));
  const double area = cross(b - a, c - a);
  double w[3] = {cross(b - target, c - target) / area, cross(c - target, a - target) / area, 0};
  w[2] = 1 - w[0] - w[1];
  // The vertex sizing at the new point: the analytic field (static remeshing) or interpolated.
  core::SizingTensor Mv = core::SizingTensor::Zero();
  if (transfer_.metric) Mv = transfer_.metric(target);
  else
    for (int k = 0; k < 3; ++k) Mv += w[k] * mesh_.sizing(vs[k]);
  // The star's smallest metric angle before and after, as the largest cosine (acos is monotone).
  double before = -1, after = -1, aspect_before = 1, aspect_after = 1;
  for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) {
    const VertexId s = m.source(g);  // every neighbour, across the border too
    const Eigen::Vector2d d = target - ev(mesh_.u(s));
    if (std::sqrt(std::max(0.0, d.dot(0.5 * (Mv + mesh_.sizing(s)) * d))) > 1) return OpStatus::EdgeTooLong;
    if (m.is_border(g)) continue;
    const VertexId p = m.target(m.next(g)), q = s;
    const Eigen::Vector2d up = ev(mesh_.u(p)), uq = ev(mesh_.u(q));
    const core::SizingTensor M = (mesh_.sizing(v) + mesh_.sizing(p) + mesh_.sizing(q)) / 3;
    const core::SizingTensor Mn = (Mv + mesh_.sizing(p) + mesh_.sizing(q)) / 3;
    // Angles at a forced corner (forced_corner) are the boundary's and do not count.
    const std::array<bool, 3> skip = {false, forced_corner(m, p), forced_corner(m, q)};
    before = std::max(before, metric_max_cosine(ev(mesh_.u(v)), up, uq, M, skip));
    after = std::max(after, metric_max_cosine(target, up, uq, Mn, skip));
    aspect_before = std::min(aspect_before, aspect_ratio(ev(mesh_.u(v)), up, uq));
    aspect_after = std::min(aspect_after, aspect_ratio(target, up, uq));
  }
  // The star's quality, compared lexicographically: first its smallest material aspect up to
  // aspect_min (METHOD.md §3's bound: a move may not make it worse, and one that raises a star
  // below the bound is taken), then its smallest metric angle.
  const double floor = aspect_floor(mesh_.sizing(v), params_.sizing.aspect_min);
  const double floor_before = std::min(aspect_before, floor), floor_after = std::min(aspect_after, floor);
  if (floor_after < floor_before) return OpStatus::LowAspect;
  // The angle must rise by more than improve.smooth_min_gain_deg (and by more than a margin of
  // 1e-13 in the cosine, so that a tie decided by rounding is no improvement).
  if (!(floor_after > floor_before) &&
      !(after < before - kCosineMargin &&
        std::acos(after) > std::acos(before) + params_.improve.smooth_min_gain_deg * M_PI / 180))
    return OpStatus::NoImprovement;
  // x, x0 and v interpolated linearly in the home face (the attribute transfer of a relocation).
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), x0 = x, vel = x;
  for (int k = 0; k < 3; ++k) {
    x += w[k] * ev(mesh_.x(vs[k]));
    x0 += w[k] * ev(mesh_.x0(vs[k]));
    vel += w[k] * ev(mesh_.velocity(vs[k]));
  }
  const double deviation_max = params_.improve.max_world_deviation * star_mean_edge(v);
  if (!(star_world_deviation(v, target, x) <= deviation_max)) return OpStatus::WorldDeviation;
  // Strain budget: the widening of the star's stretch range, plus what earlier moves charged
  // to v and its neighbours (a NaN stretch, from a degenerate face, fails the comparison).
  const auto [lo_old, hi_old] = star_stretch_range(v);
  const auto [lo_new, hi_new] = star_stretch_range(v, target, x);
  const double widening = std::max({0.0, lo_old - lo_new, hi_new - hi_old});
  double charged = strain_drift(v);
  for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) charged = std::max(charged, strain_drift(m.source(g)));
  if (!(lo_new >= lo_old - params_.improve.max_strain_change && hi_new <= hi_old + params_.improve.max_strain_change &&
        charged + widening <= params_.improve.max_strain_change))
    return OpStatus::StrainChange;
  if (widening > 0) {
    const auto charge = [&](VertexId w) {
      if (strain_drift_.size() <= w.idx()) strain_drift_.resize(m.num_vertices(), 0.0);
      strain_drift_[w.idx()] += widening;
    };
    charge(v);
    for (HalfedgeId g : CGAL::halfedges_around_target(v, m)) charge(m.source(g));
  }
  mesh_.u(v) = unew;
  mesh_.x(v) = Point3(x.x(), x.y(), x.z());
  mesh_.x0(v) = Point3(x0.x(), x0.y(), x0.z());
  mesh_.velocity(v) = Vector3(vel.x(), vel.y(), vel.z());
  mesh_.sizing(v) = Mv;
  return OpStatus::Done;
}

}  // namespace loom::remesh
