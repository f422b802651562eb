#pragma once
// The cloth mesh: a CGAL Surface_mesh of world positions with named, typed properties.
// This is the only header that declares the mesh's attributes; every module reaches them
// through the accessors below. CGAL-heavy: include it only from .cpp files that need the mesh.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <vector>

namespace loom::core {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Point2 = Kernel::Point_2;
using Vector3 = Kernel::Vector_3;
using Vector2 = Kernel::Vector_2;
using Mesh = CGAL::Surface_mesh<Point3>;
using VertexId = Mesh::Vertex_index;
using FaceId = Mesh::Face_index;
using EdgeId = Mesh::Edge_index;
using HalfedgeId = Mesh::Halfedge_index;
// Symmetric 2x2 sizing tensor in material space (units m^-2), METHOD.md §2.
using SizingTensor = Eigen::Matrix2d;

// A triangle mesh with flat material coordinates `u` and 3-D world positions `x`
// (METHOD.md §1). Properties (all created by the constructor, names prefixed "loom:"):
//   vertex: u (Point2, m), x0 start-of-step position (Point3, m), velocity (Vector3, m/s),
//           pinned (bool: a hard pin, its motion is prescribed), preserved (bool: kept by
//           remeshing, never collapsed or relocated; set for every handle vertex, hard or soft),
//           sizing (SizingTensor, m^-2)
//   face:   face_sizing (SizingTensor, m^-2)
// World positions are the Surface_mesh points themselves.
//
// Seams (panels sewn into one garment): the mesh is the panels' material triangulation, each
// panel with its own boundary, glued by a node map. Material vertices that are one world point
// share a node id, node(v) >= 0, and keep the same world position; a vertex alone at its world
// point has node -1. A sewn edge is a boundary edge of the material mesh whose face-side
// halfedge h has seam(h); its partner is the face-side halfedge of another boundary edge between
// the same two nodes, walked the other way (both panels counter-clockwise in u and the garment
// consistently oriented). Flips never touch boundary edges, so never cross a seam; a split of a
// sewn edge splits its partner at the same world point (remesh/operations.hpp).
class ClothMesh {
 public:
  ClothMesh();
  ClothMesh(const ClothMesh& other);
  ClothMesh& operator=(const ClothMesh& other);
  ClothMesh(ClothMesh&& other) noexcept;
  ClothMesh& operator=(ClothMesh&& other) noexcept;

  Mesh& mesh() { return mesh_; }
  const Mesh& mesh() const { return mesh_; }

  // Adds a vertex at material point u and world point x, at rest (v = 0, x0 = x), unpinned and
  // not preserved.
  VertexId add_vertex(const Point2& u, const Point3& x);
  // Adds a triangle (counter-clockwise in u); returns a null face when CGAL refuses it.
  FaceId add_face(VertexId a, VertexId b, VertexId c);

  // Vertex attributes.
  const Point3& x(VertexId v) const { return mesh_.point(v); }
  Point3& x(VertexId v) { return mesh_.point(v); }
  const Point2& u(VertexId v) const { return u_[v]; }
  Point2& u(VertexId v) { return u_[v]; }
  const Point3& x0(VertexId v) const { return x0_[v]; }
  Point3& x0(VertexId v) { return x0_[v]; }
  const Vector3& velocity(VertexId v) const { return vel_[v]; }
  Vector3& velocity(VertexId v) { return vel_[v]; }
  bool pinned(VertexId v) const { return pinned_[v]; }
  void set_pinned(VertexId v, bool p) { pinned_[v] = p; }
  bool preserved(VertexId v) const { return preserved_[v]; }
  void set_preserved(VertexId v, bool p) { preserved_[v] = p; }
  // Remeshing must keep this vertex where it is (pinned or preserved).
  bool kept(VertexId v) const { return pinned_[v] || preserved_[v]; }
  const SizingTensor& sizing(VertexId v) const { return sizing_[v]; }
  SizingTensor& sizing(VertexId v) { return sizing_[v]; }

  // Seams (above). A vertex's node; setting it keeps the node index up to date.
  int node(VertexId v) const { return node_[v]; }
  void set_node(VertexId v, int node);
  // A node id no vertex uses yet.
  int new_node() { return next_node_++; }
  // The vertices of node n (none for n < 0 or an unused id), in the order they joined it.
  const std::vector<VertexId>& node_vertices(int n) const;
  bool seam(HalfedgeId h) const { return seam_[h]; }
  void set_seam(HalfedgeId h, bool sewn) { seam_[h] = sewn; }
  // The sewn partner of face-side boundary halfedge h: a halfedge h2 != h with seam(h2), from a
  // vertex of h's target node to a vertex of h's source node. Null when there is none (h not
  // on a seam, or its nodes are -1). The first such halfedge when there are several (a broken
  // mesh; the invariant checker reports it).
  HalfedgeId seam_partner(HalfedgeId h) const;
  // Every sewn halfedge h2 != h from a vertex of node `from` to a vertex of node `to`.
  std::vector<HalfedgeId> sewn_halfedges(int from, int to, HalfedgeId except = HalfedgeId()) const;
  bool has_seams() const { return !node_vertices_.empty(); }

  // Face attributes.
  const SizingTensor& face_sizing(FaceId f) const { return face_sizing_[f]; }
  SizingTensor& face_sizing(FaceId f) { return face_sizing_[f]; }

  // The three vertices of a face, in the face's halfedge order (counter-clockwise in u).
  std::array<VertexId, 3> face_vertices(FaceId f) const;
  // Signed material-space area of a face (positive when counter-clockwise).
  double material_area(FaceId f) const;

  std::size_t num_vertices() const { return mesh_.number_of_vertices(); }
  std::size_t num_faces() const { return mesh_.number_of_faces(); }
  std::size_t num_edges() const { return mesh_.number_of_edges(); }

  // Removes deleted elements; renumbers every index (never keep raw indices across it).
  void collect_garbage();

 private:
  void bind_properties();

  Mesh mesh_;
  Mesh::Property_map<VertexId, Point2> u_;
  Mesh::Property_map<VertexId, Point3> x0_;
  Mesh::Property_map<VertexId, Vector3> vel_;
  Mesh::Property_map<VertexId, bool> pinned_;
  Mesh::Property_map<VertexId, bool> preserved_;
  Mesh::Property_map<VertexId, SizingTensor> sizing_;
  Mesh::Property_map<FaceId, SizingTensor> face_sizing_;
  Mesh::Property_map<VertexId, int> node_;
  Mesh::Property_map<HalfedgeId, bool> seam_;
  // node id -> its vertices (only ids >= 0 in use); rebuilt by collect_garbage.
  std::map<int, std::vector<VertexId>> node_vertices_;
  int next_node_ = 0;
  void rebuild_node_index();
};

}  // namespace loom::core
