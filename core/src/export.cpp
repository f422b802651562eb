#include "loom/core/export.hpp"

#include <array>
#include <map>
#include <vector>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"

namespace loom::core {

namespace {

// Sizes the per-row arrays for n rows (boundary and pinned cleared).
void resize_rows(MeshArrays& a, int n) {
  a.x.resize(n, 3);
  a.x0.resize(n, 3);
  a.v.resize(n, 3);
  a.u.resize(n, 2);
  a.boundary.assign(n, 0);
  a.pinned.assign(n, 0);
  a.index.to_mesh.resize(n);
}

// Row i takes vertex v's x, x0, velocity and u, and names v in the index.
void put_row(MeshArrays& a, int i, const ClothMesh& cm, VertexId v) {
  a.index.to_mesh[i] = static_cast<std::uint32_t>(v.idx());
  const Point3& p = cm.x(v);
  const Point3& p0 = cm.x0(v);
  const Vector3& vel = cm.velocity(v);
  a.x.row(i) << p.x(), p.y(), p.z();
  a.x0.row(i) << p0.x(), p0.y(), p0.z();
  a.v.row(i) << vel.x(), vel.y(), vel.z();
  a.u.row(i) << cm.u(v).x(), cm.u(v).y();
}

// Faces and hinges in a.index.to_dense's rows: every face in mesh order (with its corners'
// material coordinates in face_u when `corner_u`, the node export's), then a hinge per interior
// edge in edge order, then one per sewn pair across the seam (the panels' faces).
void put_faces_and_hinges(MeshArrays& a, const ClothMesh& cm, bool corner_u) {
  const Mesh& m = cm.mesh();
  auto dense = [&](VertexId v) { return a.index.to_dense[v.idx()]; };
  a.faces.resize(static_cast<int>(m.number_of_faces()), 3);
  if (corner_u) a.face_u.resize(static_cast<int>(m.number_of_faces()), 6);
  std::vector<int> face_dense(m.num_faces(), -1);
  int fi = 0;
  for (FaceId f : m.faces()) {
    auto vs = cm.face_vertices(f);
    a.faces.row(fi) << dense(vs[0]), dense(vs[1]), dense(vs[2]);
    if (corner_u)
      for (int k = 0; k < 3; ++k) a.face_u(fi, 2 * k) = cm.u(vs[k]).x(), a.face_u(fi, 2 * k + 1) = cm.u(vs[k]).y();
    face_dense[f.idx()] = fi++;
  }
  std::vector<std::array<int, 6>> hinges;  // 4 vertices, 2 faces
  auto hinge = [&](HalfedgeId h, HalfedgeId across) {  // h runs source -> target inside face(h)
    hinges.push_back({dense(m.source(h)), dense(m.target(h)), dense(m.target(m.next(h))),
                      dense(m.target(m.next(across))), face_dense[m.face(h).idx()], face_dense[m.face(across).idx()]});
  };
  for (EdgeId e : m.edges())
    if (!m.is_border(e)) hinge(m.halfedge(e), m.opposite(m.halfedge(e)));
  if (cm.has_seams())
    for (HalfedgeId h : m.halfedges()) {
      if (!cm.seam(h)) continue;
      const HalfedgeId p = cm.seam_partner(h);
      if (p == HalfedgeId() || p.idx() < h.idx()) continue;  // each pair once
      hinge(h, p);
    }
  a.hinges.resize(static_cast<int>(hinges.size()), 4);
  a.hinge_faces.resize(static_cast<int>(hinges.size()), 2);
  for (std::size_t i = 0; i < hinges.size(); ++i) {
    a.hinges.row(i) << hinges[i][0], hinges[i][1], hinges[i][2], hinges[i][3];
    a.hinge_faces.row(i) << hinges[i][4], hinges[i][5];
  }
}

// Rows over world nodes (mesh_arrays.hpp): the vertices of a node share the row of the first.
MeshArrays export_nodes(const ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  MeshArrays a;
  a.index.to_dense.assign(m.num_vertices(), -1);
  // Rows in the order nodes first appear; a node's row takes its first vertex's values.
  std::vector<VertexId> first;
  std::map<int, int> row_of_node;
  for (VertexId v : m.vertices()) {
    const int node = cm.node(v);
    if (node < 0) {
      a.index.to_dense[v.idx()] = static_cast<int>(first.size());
      first.push_back(v);
      continue;
    }
    const auto [it, added] = row_of_node.emplace(node, static_cast<int>(first.size()));
    if (added) first.push_back(cm.node_vertices(node).front());
    a.index.to_dense[v.idx()] = it->second;
  }
  const int n = static_cast<int>(first.size());
  resize_rows(a, n);
  for (int i = 0; i < n; ++i) put_row(a, i, cm, first[i]);
  for (VertexId v : m.vertices()) {  // a node is pinned when any of its vertices is
    const int i = a.index.to_dense[v.idx()];
    if (cm.pinned(v)) a.pinned[i] = 1;
  }
  // World boundary: an unsewn boundary edge.
  for (HalfedgeId h : m.halfedges())
    if (!m.is_border(h) && m.is_border(m.opposite(h)) && !cm.seam(h))
      a.boundary[a.index.to_dense[m.source(h).idx()]] = a.boundary[a.index.to_dense[m.target(h).idx()]] = 1;
  put_faces_and_hinges(a, cm, true);
  return a;
}

}  // namespace

MeshArrays export_arrays(const ClothMesh& cm) {
  if (cm.has_seams()) return export_nodes(cm);
  const Mesh& m = cm.mesh();
  MeshArrays a;
  const int n = static_cast<int>(m.number_of_vertices());
  resize_rows(a, n);
  a.index.to_dense.assign(m.num_vertices(), -1);  // num_vertices counts removed ones too
  int i = 0;
  for (VertexId v : m.vertices()) {
    a.index.to_dense[v.idx()] = i;
    put_row(a, i, cm, v);
    a.boundary[i] = m.is_border(v, true) ? 1 : 0;
    a.pinned[i] = cm.pinned(v) ? 1 : 0;
    ++i;
  }
  put_faces_and_hinges(a, cm, false);
  return a;
}

void import_arrays(ClothMesh& cm, const MeshArrays& a) {
  const Mesh& m = cm.mesh();
  if (a.face_u.rows() > 0) {  // rows are nodes: every vertex takes its node's row
    if (a.index.to_dense.size() != m.num_vertices())
      throw Error("import_arrays: the arrays' index covers " + std::to_string(a.index.to_dense.size()) +
                  " vertex slots but the mesh has " + std::to_string(m.num_vertices()) + " (topology changed since export)");
    for (VertexId v : m.vertices()) {
      const int i = a.index.to_dense[v.idx()];
      if (i < 0 || i >= a.num_vertices())
        throw Error("import_arrays: mesh vertex " + std::to_string(v.idx()) + " has no row (topology changed since export)");
      cm.x(v) = Point3(a.x(i, 0), a.x(i, 1), a.x(i, 2));
      cm.x0(v) = Point3(a.x0(i, 0), a.x0(i, 1), a.x0(i, 2));
      cm.velocity(v) = Vector3(a.v(i, 0), a.v(i, 1), a.v(i, 2));
    }
    return;
  }
  if (static_cast<std::size_t>(a.x.rows()) != m.number_of_vertices() ||
      a.index.to_mesh.size() != m.number_of_vertices())
    throw Error("import_arrays: arrays hold " + std::to_string(a.x.rows()) +
                " vertices but the mesh has " + std::to_string(m.number_of_vertices()) +
                " (topology changed since export)");
  for (int i = 0; i < a.num_vertices(); ++i) {
    VertexId v(a.index.to_mesh[i]);
    if (!m.has_valid_index(v) || m.is_removed(v))
      throw Error("import_arrays: dense vertex " + std::to_string(i) +
                  " maps to mesh vertex " + std::to_string(a.index.to_mesh[i]) +
                  " which does not exist");
    cm.x(v) = Point3(a.x(i, 0), a.x(i, 1), a.x(i, 2));
    cm.x0(v) = Point3(a.x0(i, 0), a.x0(i, 1), a.x0(i, 2));
    cm.velocity(v) = Vector3(a.v(i, 0), a.v(i, 1), a.v(i, 2));
  }
}

}  // namespace loom::core
