#pragma once
// The cloth mesh: a CGAL Surface_mesh of world positions with named, typed properties.
// This is the only header that declares the mesh's attributes; every module reaches them
// through the accessors below. CGAL-heavy: include it only from .cpp files that need the mesh.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Core>
#include <array>
#include <string>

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
};

}  // namespace loom::core
