// A ParaView cloth frame from the simulation's mesh (the one CGAL translation unit of export/).
#include "loom/core/cloth_mesh.hpp"
#include "loom/experiments/export/vtk_series.hpp"

namespace loom::experiments::vtk {

ClothFrame cloth_frame(const core::ClothMesh& cm, bool with_sizing) {
  const core::Mesh& m = cm.mesh();
  ClothFrame c;
  const int n = static_cast<int>(m.number_of_vertices()), nf = static_cast<int>(m.number_of_faces());
  c.x.resize(n, 3);
  c.u.resize(n, 2);
  c.velocity.resize(n, 3);
  c.faces.resize(nf, 3);
  std::vector<int> dense(m.num_vertices(), -1);
  int i = 0;
  for (core::VertexId v : m.vertices()) {
    const core::Point3& p = cm.x(v);
    const core::Vector3& vel = cm.velocity(v);
    c.x.row(i) << p.x(), p.y(), p.z();
    c.u.row(i) << cm.u(v).x(), cm.u(v).y();
    c.velocity.row(i) << vel.x(), vel.y(), vel.z();
    dense[v.idx()] = i++;
  }
  int f = 0;
  for (core::FaceId face : m.faces()) {
    const auto vs = cm.face_vertices(face);
    c.faces.row(f++) << dense[vs[0].idx()], dense[vs[1].idx()], dense[vs[2].idx()];
    if (with_sizing) c.face_sizing.push_back(cm.face_sizing(face));
  }
  return c;
}

}  // namespace loom::experiments::vtk
