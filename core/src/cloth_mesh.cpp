#include "loom/core/cloth_mesh.hpp"

namespace loom::core {

ClothMesh::ClothMesh() { bind_properties(); }

ClothMesh::ClothMesh(const ClothMesh& other) : mesh_(other.mesh_) { bind_properties(); }

ClothMesh& ClothMesh::operator=(const ClothMesh& other) {
  if (this != &other) {
    mesh_ = other.mesh_;
    bind_properties();
  }
  return *this;
}

ClothMesh::ClothMesh(ClothMesh&& other) noexcept : mesh_(std::move(other.mesh_)) {
  bind_properties();
  other.mesh_ = Mesh();
  other.bind_properties();
}

ClothMesh& ClothMesh::operator=(ClothMesh&& other) noexcept {
  if (this != &other) {
    mesh_ = std::move(other.mesh_);
    bind_properties();
    other.mesh_ = Mesh();
    other.bind_properties();
  }
  return *this;
}

// Property maps hold pointers into the mesh's property arrays, so a copied or moved mesh must
// look its maps up again by name (add_property_map returns the existing map when present).
void ClothMesh::bind_properties() {
  u_ = mesh_.add_property_map<VertexId, Point2>("loom:u", Point2(0, 0)).first;
  x0_ = mesh_.add_property_map<VertexId, Point3>("loom:x0", Point3(0, 0, 0)).first;
  vel_ = mesh_.add_property_map<VertexId, Vector3>("loom:velocity", Vector3(0, 0, 0)).first;
  pinned_ = mesh_.add_property_map<VertexId, bool>("loom:pinned", false).first;
  preserved_ = mesh_.add_property_map<VertexId, bool>("loom:preserved", false).first;
  sizing_ = mesh_.add_property_map<VertexId, SizingTensor>("loom:sizing", SizingTensor::Zero())
                .first;
  face_sizing_ =
      mesh_.add_property_map<FaceId, SizingTensor>("loom:face_sizing", SizingTensor::Zero())
          .first;
}

VertexId ClothMesh::add_vertex(const Point2& u, const Point3& x) {
  VertexId v = mesh_.add_vertex(x);
  u_[v] = u;
  x0_[v] = x;
  vel_[v] = Vector3(0, 0, 0);
  pinned_[v] = false;
  preserved_[v] = false;
  sizing_[v] = SizingTensor::Zero();
  return v;
}

FaceId ClothMesh::add_face(VertexId a, VertexId b, VertexId c) {
  FaceId f = mesh_.add_face(a, b, c);
  if (f != Mesh::null_face()) face_sizing_[f] = SizingTensor::Zero();
  return f;
}

std::array<VertexId, 3> ClothMesh::face_vertices(FaceId f) const {
  HalfedgeId h = mesh_.halfedge(f);
  return {mesh_.target(h), mesh_.target(mesh_.next(h)), mesh_.target(mesh_.next(mesh_.next(h)))};
}

double ClothMesh::material_area(FaceId f) const {
  auto vs = face_vertices(f);
  const Point2& a = u_[vs[0]];
  const Point2& b = u_[vs[1]];
  const Point2& c = u_[vs[2]];
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y()));
}

void ClothMesh::collect_garbage() { mesh_.collect_garbage(); }

}  // namespace loom::core
