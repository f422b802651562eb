#include "loom/core/soup.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::core {

std::string face_where(const TriangleSoup& soup, int t) {
  std::string s = "face " + std::to_string(t);
  if (t < static_cast<int>(soup.tri_line.size()) && soup.tri_line[t] > 0)
    s += " (" + soup.source + ":" + std::to_string(soup.tri_line[t]) + ")";
  return s;
}

std::string vertex_where(const TriangleSoup& soup, int v) {
  std::string s = "vertex " + std::to_string(v);
  if (v >= 0 && v < static_cast<int>(soup.x_line.size()) && soup.x_line[v] > 0)
    s += " (" + soup.source + ":" + std::to_string(soup.x_line[v]) + ")";
  return s;
}

namespace {

// The corner of a face with the largest coordinate magnitude (the one that makes it overflow).
template <class P>
int largest_corner(const std::vector<P>& p, const std::array<int, 3>& tr, double* magnitude) {
  int best = tr[0];
  *magnitude = -1;
  for (int k = 0; k < 3; ++k) {
    const double m = p[tr[k]].cwiseAbs().maxCoeff();
    if (m > *magnitude) *magnitude = m, best = tr[k];
  }
  return best;
}

struct DirectedUse {
  int tri;
  bool forward;  // the triangle walks the edge from the smaller to the larger index
};

// Union-find over the triangles around one vertex.
int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

std::string node_where(const TriangleSoup& soup, int node) {
  for (std::size_t i = 0; i < soup.node.size(); ++i)
    if (soup.node[i] == node) {
      std::string s = "node " + std::to_string(node);
      if (i < soup.x_line.size() && soup.x_line[i] > 0) s += " (" + soup.source + ":" + std::to_string(soup.x_line[i]) + ")";
      return s;
    }
  return "node " + std::to_string(node);
}

// The seam checks of validate_soup (soup.hpp), on the triangles that passed the others.
void seam_violations(const TriangleSoup& soup, const std::vector<bool>& tri_ok, std::vector<Violation>& out) {
  const int n = static_cast<int>(soup.x.size());
  if (static_cast<int>(soup.node.size()) != n) {
    out.push_back({"seam_node_count", soup.source,
                   std::to_string(soup.node.size()) + " nodes for " + std::to_string(n) + " vertices"});
    return;
  }
  std::map<int, std::vector<int>> members;
  for (int i = 0; i < n; ++i) members[soup.node[i]].push_back(i);
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
    if (!tri_ok[t]) continue;
    const auto& tr = soup.tris[t];
    for (int k = 0; k < 3; ++k)
      if (soup.node[tr[k]] == soup.node[tr[(k + 1) % 3]]) {
        out.push_back({"seam_vertex", face_where(soup, t),
                       "two corners are one world point (" + node_where(soup, soup.node[tr[k]]) + ")"});
        break;
      }
  }
  for (const auto& [node, vs] : members)
    for (int v : vs)
      if (soup.x[v] != soup.x[vs[0]]) {
        out.push_back({"seam_open", node_where(soup, node),
                       vertex_where(soup, v) + " and " + vertex_where(soup, vs[0]) + " share the node at different world points"});
        break;
      }
  // Material edges (undirected) with their faces, then the world edges (node pairs) they make.
  std::map<std::pair<int, int>, std::vector<DirectedUse>> edges;
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
    if (!tri_ok[t]) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = soup.tris[t][k], b = soup.tris[t][(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  }
  struct WorldUse {
    int tri;
    int from, to;  // nodes, in the face's direction
    bool boundary;
    int a, b;      // the material vertices, in the face's direction
  };
  std::map<std::pair<int, int>, std::vector<WorldUse>> world;
  std::vector<bool> on_boundary(n, false), sewn(n, false);
  for (const auto& [e, us] : edges)
    for (const auto& d : us) {
      const int a = d.forward ? e.first : e.second, b = d.forward ? e.second : e.first;
      const int na = soup.node[a], nb = soup.node[b];
      world[{std::min(na, nb), std::max(na, nb)}].push_back({d.tri, na, nb, us.size() == 1, a, b});
      if (us.size() == 1) on_boundary[a] = on_boundary[b] = true;
    }
  for (const auto& [w, us] : world) {
    const std::string where = "world edge between " + node_where(soup, w.first) + " and " + node_where(soup, w.second);
    if (us.size() > 2) {
      out.push_back({"seam_non_manifold", where, "used by " + std::to_string(us.size()) + " faces"});
      continue;
    }
    if (us.size() != 2 || !us[0].boundary || !us[1].boundary) continue;
    if (us[0].a == us[1].a || us[0].a == us[1].b || us[0].b == us[1].b || us[0].b == us[1].a) {
      // both sides of the seam through one material vertex: a dart, or a panel sewn to itself
      // up to a point; every node of a seam needs one material vertex per side
      out.push_back({"seam_vertex", where,
                     face_where(soup, us[0].tri) + " and " + face_where(soup, us[1].tri) +
                         " are sewn through one material vertex (a dart): give each side of the seam its own vt there"});
      continue;
    }
    if (us[0].from == us[1].from)  // (its vertices still count as sewn: one violation, not three)
      out.push_back({"seam_orientation", where,
                     face_where(soup, us[0].tri) + " and " + face_where(soup, us[1].tri) +
                         " walk the sewn edge the same way (panels of opposite orientation)"});
    for (const auto& u : us)
      for (int k = 0; k < 3; ++k)
        if (soup.node[soup.tris[u.tri][k]] == u.from || soup.node[soup.tris[u.tri][k]] == u.to)
          sewn[soup.tris[u.tri][k]] = true;
  }
  for (const auto& [node, vs] : members) {
    if (vs.size() < 2) continue;
    for (int v : vs)
      if (!on_boundary[v] || !sewn[v]) {
        out.push_back({"seam_vertex", vertex_where(soup, v),
                       std::string(on_boundary[v] ? "shares " : "an interior vertex shares ") + node_where(soup, node) +
                           (on_boundary[v] ? " but no sewn edge: the panels touch at a point only"
                                           : ": panels may be sewn along their boundaries only")});
        break;
      }
  }
}

}  // namespace

std::vector<Violation> validate_soup(const TriangleSoup& soup) {
  std::vector<Violation> out;
  const int n = static_cast<int>(soup.x.size());
  if (soup.u.size() != soup.x.size())
    out.push_back({"material_coordinates_missing", soup.source,
                   std::to_string(soup.u.size()) + " material coordinates for " +
                       std::to_string(n) + " vertices"});
  if (soup.tris.empty()) out.push_back({"empty_mesh", soup.source, "the mesh has no faces"});
  for (int i = 0; i < n; ++i) {
    if (!soup.x[i].allFinite())
      out.push_back({"non_finite_value", vertex_where(soup, i), "world position is NaN or infinite"});
    if (i < static_cast<int>(soup.u.size()) && !soup.u[i].allFinite())
      out.push_back({"non_finite_value", vertex_where(soup, i), "material coordinate is NaN or infinite"});
  }
  if (!out.empty()) return out;

  std::vector<int> uses(n, 0);
  std::vector<bool> tri_ok(soup.tris.size(), true);
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
    const auto& tr = soup.tris[t];
    for (int k = 0; k < 3; ++k) {
      if (tr[k] < 0 || tr[k] >= n) {
        out.push_back({"index_out_of_range", face_where(soup, t),
                       "vertex index " + std::to_string(tr[k]) + " outside [0, " +
                           std::to_string(n) + ")"});
        tri_ok[t] = false;
      }
    }
    if (!tri_ok[t]) continue;
    if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2]) {
      out.push_back({"degenerate_face", face_where(soup, t), "a vertex appears twice in the face"});
      tri_ok[t] = false;
      continue;
    }
    for (int k = 0; k < 3; ++k) ++uses[tr[k]];
  }
  for (int i = 0; i < n; ++i)
    if (uses[i] == 0)
      out.push_back({"isolated_vertex", "vertex " + std::to_string(i), "the vertex belongs to no face"});

  // Edges: at most two faces, walked in opposite directions.
  std::map<std::pair<int, int>, std::vector<DirectedUse>> edges;
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
    if (!tri_ok[t]) continue;
    const auto& tr = soup.tris[t];
    for (int k = 0; k < 3; ++k) {
      int a = tr[k], b = tr[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  }
  for (const auto& [e, us] : edges) {
    std::string where = "edge " + std::to_string(e.first) + "-" + std::to_string(e.second);
    if (us.size() > 2) {
      std::string faces;
      for (const auto& d : us) faces += (faces.empty() ? "" : ", ") + face_where(soup, d.tri);
      out.push_back({"non_manifold_edge", where, "shared by " + std::to_string(us.size()) + " faces: " + faces});
    } else if (us.size() == 2 && us[0].forward == us[1].forward) {
      out.push_back({"inconsistent_orientation", where,
                     face_where(soup, us[0].tri) + " and " + face_where(soup, us[1].tri) +
                         " walk the edge in the same direction"});
    }
  }

  // Vertices: the faces around each vertex must form one fan (connected across shared edges).
  std::vector<std::vector<int>> around(n);
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t)
    if (tri_ok[t])
      for (int k = 0; k < 3; ++k) around[soup.tris[t][k]].push_back(t);
  for (int v = 0; v < n; ++v) {
    const auto& fs = around[v];
    if (fs.size() < 2) continue;
    std::vector<int> parent(fs.size());
    std::iota(parent.begin(), parent.end(), 0);
    std::map<int, int> first_with_neighbor;  // neighbour vertex -> local face index
    for (int i = 0; i < static_cast<int>(fs.size()); ++i) {
      const auto& tr = soup.tris[fs[i]];
      for (int k = 0; k < 3; ++k) {
        int w = tr[k];
        if (w == v) continue;
        auto [it, inserted] = first_with_neighbor.emplace(w, i);
        if (!inserted) parent[find_root(parent, i)] = find_root(parent, it->second);
      }
    }
    int fans = 0;
    for (int i = 0; i < static_cast<int>(fs.size()); ++i)
      if (find_root(parent, i) == i) ++fans;
    if (fans > 1)
      out.push_back({"non_manifold_vertex", "vertex " + std::to_string(v),
                     "its faces form " + std::to_string(fans) + " separate fans (pinched)"});
  }

  if (!soup.node.empty()) seam_violations(soup, tri_ok, out);

  // Coordinates so large that a face's area (a cross product) overflows a double: every length,
  // area and force computed from them would be infinite. World coordinates first (material
  // coordinates made from the mesh's plane inherit their size).
  std::vector<bool> overflow_reported(n, false);
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
    if (!tri_ok[t]) continue;
    const auto& tr = soup.tris[t];
    const bool world = !(soup.x[tr[1]] - soup.x[tr[0]]).cross(soup.x[tr[2]] - soup.x[tr[0]]).allFinite();
    const bool material =
        !world && soup.u.size() == soup.x.size() &&
        !std::isfinite((soup.u[tr[1]] - soup.u[tr[0]]).x() * (soup.u[tr[2]] - soup.u[tr[0]]).y() -
                       (soup.u[tr[1]] - soup.u[tr[0]]).y() * (soup.u[tr[2]] - soup.u[tr[0]]).x());
    if (!world && !material) continue;
    double magnitude = 0;
    const int v = world ? largest_corner(soup.x, tr, &magnitude) : largest_corner(soup.u, tr, &magnitude);
    tri_ok[t] = false;
    if (overflow_reported[v]) continue;
    overflow_reported[v] = true;
    out.push_back({"coordinate_overflow", vertex_where(soup, v),
                   std::string(world ? "world coordinate too large (" : "material coordinate too large (") +
                       num(magnitude) + "): coordinates overflow in the area computation of " +
                       face_where(soup, t)});
  }

  // Material triangles: positively oriented, decided exactly. When faces disagree in orientation
  // (reported above), which of them is "clockwise" is arbitrary (material coordinates made from
  // the mesh's plane follow the majority): only that disagreement is reported, not the faces of
  // one side as inverted as well. Degenerate triangles are reported either way.
  bool orientation_disagrees = false;
  for (const auto& v : out) orientation_disagrees |= v.kind == "inconsistent_orientation";
  if (soup.u.size() == soup.x.size()) {
    for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
      if (!tri_ok[t]) continue;
      const auto& tr = soup.tris[t];
      Point2 a(soup.u[tr[0]].x(), soup.u[tr[0]].y());
      Point2 b(soup.u[tr[1]].x(), soup.u[tr[1]].y());
      Point2 c(soup.u[tr[2]].x(), soup.u[tr[2]].y());
      auto o = CGAL::orientation(a, b, c);
      if (o == CGAL::NEGATIVE && !orientation_disagrees)
        out.push_back({"inverted_material_triangle", face_where(soup, t),
                       "clockwise in material space (vt); faces must be counter-clockwise in u"});
      else if (o == CGAL::COLLINEAR)
        out.push_back({"degenerate_material_triangle", face_where(soup, t),
                       "zero material-space area"});
    }
  }
  return out;
}

namespace {
// Gives the vertices of shared nodes their node ids and marks the sewn edges: every face-side
// boundary halfedge whose two nodes a boundary halfedge also joins the other way.
void sew(ClothMesh& cm, const TriangleSoup& soup, const std::vector<VertexId>& ids) {
  std::map<int, int> count;
  for (int n : soup.node) ++count[n];
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (count[soup.node[i]] > 1) cm.set_node(ids[i], soup.node[i]);
  const Mesh& m = cm.mesh();
  std::map<std::pair<int, int>, std::vector<HalfedgeId>> boundary;
  for (HalfedgeId h : m.halfedges()) {
    if (m.is_border(h) || !m.is_border(m.opposite(h))) continue;
    const int a = cm.node(m.source(h)), b = cm.node(m.target(h));
    if (a >= 0 && b >= 0) boundary[{a, b}].push_back(h);
  }
  for (const auto& [key, hs] : boundary)
    if (boundary.count({key.second, key.first}))
      for (HalfedgeId h : hs) cm.set_seam(h, true);
}
}  // namespace

ClothMesh build_cloth_mesh(const TriangleSoup& soup) {
  auto vs = validate_soup(soup);
  if (!vs.empty())
    throw MeshError(soup.source + ": not a valid cloth mesh (" + std::to_string(vs.size()) +
                    " problem" + (vs.size() > 1 ? "s" : "") + ")\n" + format_violations(vs));
  ClothMesh cm;
  std::vector<VertexId> ids;
  ids.reserve(soup.x.size());
  for (std::size_t i = 0; i < soup.x.size(); ++i)
    ids.push_back(cm.add_vertex(Point2(soup.u[i].x(), soup.u[i].y()),
                                Point3(soup.x[i].x(), soup.x[i].y(), soup.x[i].z())));
  for (int t = 0; t < static_cast<int>(soup.tris.size()); ++t) {
    const auto& tr = soup.tris[t];
    if (cm.add_face(ids[tr[0]], ids[tr[1]], ids[tr[2]]) == Mesh::null_face())
      throw MeshError(face_where(soup, t) + ": the halfedge structure refused the face");
  }
  if (!soup.node.empty()) sew(cm, soup, ids);
  return cm;
}

}  // namespace loom::core
