#include "loom/core/cloth_mesh.hpp"

#include <CGAL/boost/graph/iterator.h>

#include <algorithm>

namespace loom::core {

ClothMesh::ClothMesh() { bind_properties(); }

// A copy keeps every element index (the Surface_mesh copies its removed elements too), so the
// node index carries over as it is.
ClothMesh::ClothMesh(const ClothMesh& other)
    : mesh_(other.mesh_), node_vertices_(other.node_vertices_), next_node_(other.next_node_) {
  bind_properties();
}

ClothMesh& ClothMesh::operator=(const ClothMesh& other) {
  if (this != &other) {
    mesh_ = other.mesh_;
    node_vertices_ = other.node_vertices_;
    next_node_ = other.next_node_;
    bind_properties();
  }
  return *this;
}

ClothMesh::ClothMesh(ClothMesh&& other) noexcept
    : mesh_(std::move(other.mesh_)), node_vertices_(std::move(other.node_vertices_)), next_node_(other.next_node_) {
  bind_properties();
  other.mesh_ = Mesh();
  other.node_vertices_.clear();
  other.next_node_ = 0;
  other.bind_properties();
}

ClothMesh& ClothMesh::operator=(ClothMesh&& other) noexcept {
  if (this != &other) {
    mesh_ = std::move(other.mesh_);
    node_vertices_ = std::move(other.node_vertices_);
    next_node_ = other.next_node_;
    bind_properties();
    other.mesh_ = Mesh();
    other.node_vertices_.clear();
    other.next_node_ = 0;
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
  node_ = mesh_.add_property_map<VertexId, int>("loom:node", -1).first;
  seam_ = mesh_.add_property_map<HalfedgeId, bool>("loom:seam", false).first;
}

void ClothMesh::set_node(VertexId v, int n) {
  const int old = node_[v];
  if (old == n) return;
  if (old >= 0) {
    auto it = node_vertices_.find(old);
    if (it != node_vertices_.end()) {
      auto& list = it->second;
      list.erase(std::remove(list.begin(), list.end(), v), list.end());
      if (list.empty()) node_vertices_.erase(it);
    }
  }
  node_[v] = n;
  if (n >= 0) {
    node_vertices_[n].push_back(v);
    next_node_ = std::max(next_node_, n + 1);
  }
}

const std::vector<VertexId>& ClothMesh::node_vertices(int n) const {
  static const std::vector<VertexId> none;
  auto it = node_vertices_.find(n);
  return it == node_vertices_.end() ? none : it->second;
}

std::vector<HalfedgeId> ClothMesh::sewn_halfedges(int from, int to, HalfedgeId except) const {
  std::vector<HalfedgeId> out;
  if (from < 0 || to < 0) return out;
  for (VertexId a : node_vertices(from))
    for (HalfedgeId h : CGAL::halfedges_around_source(a, mesh_))
      if (h != except && seam_[h] && node_[mesh_.target(h)] == to) out.push_back(h);
  return out;
}

HalfedgeId ClothMesh::seam_partner(HalfedgeId h) const {
  const int a = node_[mesh_.source(h)], b = node_[mesh_.target(h)];
  const std::vector<HalfedgeId> found = sewn_halfedges(b, a, h);
  return found.empty() ? HalfedgeId() : found.front();
}

void ClothMesh::rebuild_node_index() {
  node_vertices_.clear();
  for (VertexId v : mesh_.vertices())
    if (node_[v] >= 0) {
      node_vertices_[node_[v]].push_back(v);
      next_node_ = std::max(next_node_, node_[v] + 1);
    }
}

VertexId ClothMesh::add_vertex(const Point2& u, const Point3& x) {
  VertexId v = mesh_.add_vertex(x);
  u_[v] = u;
  x0_[v] = x;
  vel_[v] = Vector3(0, 0, 0);
  pinned_[v] = false;
  preserved_[v] = false;
  sizing_[v] = SizingTensor::Zero();
  node_[v] = -1;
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

void ClothMesh::collect_garbage() {
  mesh_.collect_garbage();
  rebuild_node_index();  // vertex indices changed
}

}  // namespace loom::core
