#include "loom/core/export.hpp"

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"

namespace loom::core {

MeshArrays export_arrays(const ClothMesh& cm) {
  const Mesh& m = cm.mesh();
  MeshArrays a;
  const int n = static_cast<int>(m.number_of_vertices());
  a.x.resize(n, 3);
  a.x0.resize(n, 3);
  a.v.resize(n, 3);
  a.u.resize(n, 2);
  a.boundary.assign(n, 0);
  a.pinned.assign(n, 0);
  a.index.to_mesh.resize(n);
  a.index.to_dense.assign(m.num_vertices(), -1);  // num_vertices counts removed ones too
  int i = 0;
  for (VertexId v : m.vertices()) {
    a.index.to_mesh[i] = static_cast<std::uint32_t>(v.idx());
    a.index.to_dense[v.idx()] = i;
    const Point3& p = cm.x(v);
    const Point3& p0 = cm.x0(v);
    const Vector3& vel = cm.velocity(v);
    a.x.row(i) << p.x(), p.y(), p.z();
    a.x0.row(i) << p0.x(), p0.y(), p0.z();
    a.v.row(i) << vel.x(), vel.y(), vel.z();
    a.u.row(i) << cm.u(v).x(), cm.u(v).y();
    a.boundary[i] = m.is_border(v, true) ? 1 : 0;
    a.pinned[i] = cm.pinned(v) ? 1 : 0;
    ++i;
  }
  auto dense = [&](VertexId v) { return a.index.to_dense[v.idx()]; };

  a.faces.resize(static_cast<int>(m.number_of_faces()), 3);
  std::vector<int> face_dense(m.num_faces(), -1);
  int fi = 0;
  for (FaceId f : m.faces()) {
    auto vs = cm.face_vertices(f);
    a.faces.row(fi) << dense(vs[0]), dense(vs[1]), dense(vs[2]);
    face_dense[f.idx()] = fi;
    ++fi;
  }

  int nh = 0;
  for (EdgeId e : m.edges())
    if (!m.is_border(e)) ++nh;
  a.hinges.resize(nh, 4);
  a.hinge_faces.resize(nh, 2);
  int hi = 0;
  for (EdgeId e : m.edges()) {
    if (m.is_border(e)) continue;
    HalfedgeId h = m.halfedge(e);   // runs source -> target inside face(h)
    HalfedgeId o = m.opposite(h);
    a.hinges.row(hi) << dense(m.source(h)), dense(m.target(h)), dense(m.target(m.next(h))),
        dense(m.target(m.next(o)));
    a.hinge_faces.row(hi) << face_dense[m.face(h).idx()], face_dense[m.face(o).idx()];
    ++hi;
  }
  return a;
}

void import_arrays(ClothMesh& cm, const MeshArrays& a) {
  const Mesh& m = cm.mesh();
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
