#include "loom/core/invariants.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/format.hpp"

namespace loom::core {

namespace {

std::string vid(VertexId v) { return "vertex " + std::to_string(v.idx()); }
std::string fid(FaceId f) { return "face " + std::to_string(f.idx()); }
std::string hid(HalfedgeId h) { return "halfedge " + std::to_string(h.idx()); }
std::string eid(const Mesh& m, HalfedgeId h) {
  return "edge " + std::to_string(m.source(h).idx()) + "-" + std::to_string(m.target(h).idx());
}

bool finite(const Point3& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }
bool finite(const Vector3& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()); }
bool finite(const Point2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

int count_boundary_loops(const Mesh& m) {
  std::vector<char> seen(m.num_halfedges(), 0);
  int loops = 0;
  for (HalfedgeId h : m.halfedges()) {
    if (!m.is_border(h) || seen[h.idx()]) continue;
    ++loops;
    HalfedgeId g = h;
    std::size_t guard = 0;
    do {
      seen[g.idx()] = 1;
      g = m.next(g);
    } while (g != h && ++guard <= m.num_halfedges());
  }
  return loops;
}

int count_components(const Mesh& m) {
  std::vector<int> comp(m.num_vertices(), -1);
  int c = 0;
  std::vector<VertexId> stack;
  for (VertexId v : m.vertices()) {
    if (comp[v.idx()] >= 0) continue;
    comp[v.idx()] = c;
    stack.push_back(v);
    while (!stack.empty()) {
      VertexId w = stack.back();
      stack.pop_back();
      if (m.is_isolated(w)) continue;
      for (HalfedgeId h : CGAL::halfedges_around_target(w, m)) {
        VertexId s = m.source(h);
        if (comp[s.idx()] < 0) comp[s.idx()] = c, stack.push_back(s);
      }
    }
    ++c;
  }
  return c;
}

Eigen::Vector2d ev(const Point2& p) { return {p.x(), p.y()}; }

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  Eigen::Vector2d ab = b - a;
  double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Pointer-level consistency. Returns false when the structure is too broken to circulate.
bool check_connectivity(const Mesh& m, std::vector<Violation>& out) {
  bool ok = true;
  auto bad = [&](const std::string& where, const std::string& what) {
    out.push_back({"invalid_halfedge", where, what});
    ok = false;
  };
  const std::size_t nh = m.num_halfedges();
  for (HalfedgeId h : m.halfedges()) {
    HalfedgeId n = m.next(h), p = m.prev(h), o = m.opposite(h);
    if (!m.has_valid_index(n) || m.is_removed(n)) { bad(hid(h), "next is invalid"); continue; }
    if (!m.has_valid_index(p) || m.is_removed(p)) { bad(hid(h), "prev is invalid"); continue; }
    if (m.prev(n) != h) bad(hid(h), "prev(next(h)) != h");
    if (m.next(p) != h) bad(hid(h), "next(prev(h)) != h");
    if (o == h || m.opposite(o) != h) bad(hid(h), "opposite is inconsistent");
    VertexId t = m.target(h);
    if (!m.has_valid_index(t) || m.is_removed(t)) { bad(hid(h), "target is invalid"); continue; }
    if (m.face(n) != m.face(h)) bad(hid(h), "next(h) lies in another face");
  }
  for (VertexId v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    HalfedgeId h = m.halfedge(v);
    if (!m.has_valid_index(h) || m.is_removed(h) || m.target(h) != v)
      bad(vid(v), "its halfedge does not point to it");
  }
  for (FaceId f : m.faces()) {
    HalfedgeId h = m.halfedge(f);
    if (!m.has_valid_index(h) || m.is_removed(h) || m.face(h) != f)
      bad(fid(f), "its halfedge does not bound it");
  }
  if (!ok) return false;
  // Face cycles: every face a triangle; walking a face never runs away.
  for (FaceId f : m.faces()) {
    HalfedgeId h = m.halfedge(f), g = h;
    std::size_t deg = 0;
    do {
      g = m.next(g);
      ++deg;
    } while (g != h && deg <= nh);
    if (deg > nh) return bad(fid(f), "its halfedge cycle never closes"), false;
    if (deg != 3)
      out.push_back({"non_triangle_face", fid(f), "has " + std::to_string(deg) + " sides"});
  }
  // Orientation: the halfedge after h starts where h ends, i.e. consecutive halfedges of a
  // face chain head to tail (a flipped face breaks this against its neighbours' opposites).
  for (HalfedgeId h : m.halfedges()) {
    if (m.target(m.prev(h)) != m.source(h))
      out.push_back({"inconsistent_orientation", eid(m, h), "face cycle does not chain head to tail"});
  }
  return true;
}

}  // namespace

bool any_sewn(const ClothMesh& cm) {
  for (HalfedgeId h : cm.mesh().halfedges())
    if (cm.seam(h)) return true;
  return false;
}

// Seams (cloth_mesh.hpp): every sewn halfedge is the face side of a boundary edge between two
// shared nodes with exactly one sewn partner walking it the other way, and no other edge joins
// those nodes (seam_partner); no two sewn halfedges walk one world edge the same way
// (seam_orientation); the vertices of a node are one world point (seam_open), a node has at
// least two vertices, each on the boundary (seam_vertex), and the node index matches the
// vertices' nodes (seam_index).
void check_seams(const ClothMesh& cm, std::vector<Violation>& out) {
  const Mesh& m = cm.mesh();
  std::map<std::pair<int, int>, int> edges_between;  // node pair (sorted) -> edges joining them
  for (EdgeId e : m.edges()) {
    const int a = cm.node(m.vertex(e, 0)), b = cm.node(m.vertex(e, 1));
    if (a >= 0 && b >= 0) ++edges_between[{std::min(a, b), std::max(a, b)}];
  }
  for (HalfedgeId h : m.halfedges()) {
    if (!cm.seam(h)) continue;
    const int a = cm.node(m.source(h)), b = cm.node(m.target(h));
    if (m.is_border(h) || !m.is_border(m.opposite(h)) || a < 0 || b < 0) {
      out.push_back({"seam_partner", eid(m, h) + " (" + hid(h) + ")",
                     "sewn but not the face side of a boundary edge between two shared nodes"});
      continue;
    }
    const auto back = cm.sewn_halfedges(b, a, h), same = cm.sewn_halfedges(a, b, h);
    if (back.size() != 1)
      out.push_back({"seam_partner", eid(m, h) + " (" + hid(h) + ")",
                     std::to_string(back.size()) + " sewn partners between nodes " + std::to_string(b) + " and " +
                         std::to_string(a) + " (one expected: the seam " + (back.empty() ? "opened)" : "is non-manifold)")});
    if (!same.empty())
      out.push_back({"seam_orientation", eid(m, h) + " (" + hid(h) + ")",
                     "another sewn halfedge walks nodes " + std::to_string(a) + " -> " + std::to_string(b) + " the same way"});
    const int joining = edges_between[{std::min(a, b), std::max(a, b)}];
    if (joining > 2)
      out.push_back({"seam_partner", eid(m, h) + " (" + hid(h) + ")",
                     std::to_string(joining) + " edges join nodes " + std::to_string(a) + " and " + std::to_string(b)});
  }
  std::map<int, std::vector<VertexId>> members;
  for (VertexId v : m.vertices())
    if (cm.node(v) >= 0) members[cm.node(v)].push_back(v);
  for (const auto& [node, vs] : members) {
    const std::string where = "node " + std::to_string(node);
    if (vs.size() < 2) out.push_back({"seam_vertex", where + " (" + vid(vs[0]) + ")", "a node with one vertex: its seam opened"});
    for (VertexId v : vs) {
      if (cm.x(v) != cm.x(vs[0])) {
        out.push_back({"seam_open", where, vid(v) + " and " + vid(vs[0]) + " are at different world points"});
        break;
      }
    }
    for (VertexId v : vs)
      if (!m.is_border(v, false)) out.push_back({"seam_vertex", where + " (" + vid(v) + ")", "an interior vertex on a node"});
    std::vector<VertexId> indexed = cm.node_vertices(node);
    std::vector<VertexId> sorted = vs;
    std::sort(indexed.begin(), indexed.end());
    std::sort(sorted.begin(), sorted.end());
    if (indexed != sorted) out.push_back({"seam_index", where, "the node index does not list the node's vertices"});
  }
}

InvariantReport check_invariants(const ClothMesh& cm, const InvariantReference* ref) {
  const Mesh& m = cm.mesh();
  InvariantReport r;
  auto& out = r.violations;
  if (!check_connectivity(m, out)) return r;

  // Manifold vertices: circulation around v reaches every halfedge that targets v, and crosses
  // at most one border halfedge. Duplicate edges: no two halfedges into v from the same vertex.
  std::vector<int> into(m.num_vertices(), 0);
  for (HalfedgeId h : m.halfedges()) ++into[m.target(h).idx()];
  for (VertexId v : m.vertices()) {
    if (!finite(cm.x(v)) || !finite(cm.u(v)) || !finite(cm.x0(v)) || !finite(cm.velocity(v)))
      out.push_back({"non_finite_value", vid(v), "x, u, x0 or velocity is NaN or infinite"});
    if (m.is_isolated(v)) {
      out.push_back({"isolated_vertex", vid(v), "belongs to no face"});
      continue;
    }
    int reached = 0, borders = 0;
    std::vector<std::uint32_t> sources;
    HalfedgeId h0 = m.halfedge(v), h = h0;
    do {
      ++reached;
      if (m.is_border(h)) ++borders;
      sources.push_back(m.source(h).idx());
      h = m.opposite(m.next(h));
    } while (h != h0 && reached <= into[v.idx()]);
    if (reached != into[v.idx()] || borders > 1)
      out.push_back({"non_manifold_vertex", vid(v),
                     std::to_string(into[v.idx()]) + " incident halfedges, " +
                         std::to_string(reached) + " in its fan, " + std::to_string(borders) +
                         " border crossings"});
    std::sort(sources.begin(), sources.end());
    for (std::size_t i = 1; i < sources.size(); ++i)
      if (sources[i] == sources[i - 1] && sources[i] < v.idx())
        out.push_back({"duplicate_edge",
                       "edge " + std::to_string(sources[i]) + "-" + std::to_string(v.idx()),
                       "two edges join the same pair of vertices"});
  }

  if (cm.has_seams() || any_sewn(cm)) check_seams(cm, out);

  // Material triangles, exactly.
  double area = 0;
  for (FaceId f : m.faces()) {
    auto vs = cm.face_vertices(f);
    auto o = CGAL::orientation(cm.u(vs[0]), cm.u(vs[1]), cm.u(vs[2]));
    if (o == CGAL::NEGATIVE)
      out.push_back({"inverted_material_triangle", fid(f),
                     "vertices " + std::to_string(vs[0].idx()) + ", " + std::to_string(vs[1].idx()) +
                         ", " + std::to_string(vs[2].idx()) + " are clockwise in u"});
    else if (o == CGAL::COLLINEAR)
      out.push_back({"degenerate_material_triangle", fid(f), "zero area in u"});
    area += cm.material_area(f);
  }

  r.euler_characteristic = static_cast<long>(m.number_of_vertices()) -
                           static_cast<long>(m.number_of_edges()) +
                           static_cast<long>(m.number_of_faces());
  r.boundary_loops = count_boundary_loops(m);
  r.components = count_components(m);
  r.material_area = area;
  if (!ref) return r;

  if (r.euler_characteristic != ref->euler_characteristic)
    out.push_back({"euler_characteristic", "mesh",
                   std::to_string(r.euler_characteristic) + " (reference " +
                       std::to_string(ref->euler_characteristic) + ")"});
  if (r.boundary_loops != ref->boundary_loops)
    out.push_back({"boundary_loops", "mesh",
                   std::to_string(r.boundary_loops) + " (reference " +
                       std::to_string(ref->boundary_loops) + ")"});
  if (std::abs(area - ref->material_area) > ref->area_rel_tolerance * std::abs(ref->material_area))
    out.push_back({"material_area", "mesh",
                   num(area) + " m^2 (reference " + num(ref->material_area) + ")"});

  // Boundary: every boundary vertex on the reference polyline, every corner still there.
  const double tol = ref->boundary_rel_tolerance * ref->bbox_diagonal;
  std::map<std::pair<double, double>, VertexId> boundary_at;
  for (VertexId v : m.vertices()) {
    if (!m.is_border(v, true)) continue;
    Eigen::Vector2d p = ev(cm.u(v));
    boundary_at[{p.x(), p.y()}] = v;
    double best = INFINITY;
    for (const auto& s : ref->boundary_segments) {
      best = std::min(best, point_segment_distance(p, s[0], s[1]));
      if (best <= tol) break;
    }
    if (best > tol)
      out.push_back({"boundary_moved", vid(v),
                     "boundary vertex lies " + num(best) + " m off the reference boundary"});
  }
  for (const auto& c : ref->boundary_corners)
    if (!boundary_at.count({c.x(), c.y()}))
      out.push_back({"boundary_corner_missing",
                     "u (" + num(c.x()) + ", " + num(c.y()) + ")",
                     "a corner of the material boundary was removed"});

  std::map<std::pair<double, double>, bool> pinned_at;
  for (VertexId v : m.vertices())
    if (cm.kept(v)) pinned_at[{cm.u(v).x(), cm.u(v).y()}] = true;
  for (const auto& p : ref->pinned_u)
    if (!pinned_at.count({p.x(), p.y()}))
      out.push_back({"pinned_vertex_missing",
                     "u (" + num(p.x()) + ", " + num(p.y()) + ")",
                     "no pinned or preserved vertex remains at this material point"});
  return r;
}

InvariantReference make_reference(ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  InvariantReference ref;
  InvariantReport r = check_invariants(cm, nullptr);
  ref.euler_characteristic = r.euler_characteristic;
  ref.boundary_loops = r.boundary_loops;
  ref.material_area = r.material_area;
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (VertexId v : m.vertices()) {
    lo = lo.cwiseMin(ev(cm.u(v)));
    hi = hi.cwiseMax(ev(cm.u(v)));
    if (cm.kept(v)) ref.pinned_u.push_back(ev(cm.u(v)));
  }
  ref.bbox_diagonal = m.number_of_vertices() ? (hi - lo).norm() : 0.0;
  std::vector<VertexId> corners;
  for (HalfedgeId h : m.halfedges()) {
    if (!m.is_border(h)) continue;
    ref.boundary_segments.push_back({ev(cm.u(m.source(h))), ev(cm.u(m.target(h)))});
    // target(h) is a corner when the boundary turns there (exact predicate).
    VertexId a = m.source(h), b = m.target(h), c = m.target(m.next(h));
    if (CGAL::orientation(cm.u(a), cm.u(b), cm.u(c)) != CGAL::COLLINEAR) {
      ref.boundary_corners.push_back(ev(cm.u(b)));
      corners.push_back(b);
    }
  }
  // The checker requires exactly these corners; the operations keep every preserved vertex.
  for (VertexId v : corners) cm.set_preserved(v, true);
  return ref;
}

long mark_reference_corners(ClothMesh& cm, const InvariantReference& ref) {
  std::set<std::pair<double, double>> corners;
  for (const Eigen::Vector2d& c : ref.boundary_corners) corners.insert({c.x(), c.y()});
  long marked = 0;
  for (VertexId v : cm.mesh().vertices())
    if (!cm.preserved(v) && corners.count({cm.u(v).x(), cm.u(v).y()})) {
      cm.set_preserved(v, true);
      ++marked;
    }
  return marked;
}

}  // namespace loom::core
