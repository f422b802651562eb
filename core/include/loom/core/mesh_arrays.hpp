#pragma once
// Dense arrays of a cloth mesh for the physics module. CGAL-free: physics includes this header.
// Vertices are numbered 0..n-1 in the mesh's vertex order; `index` maps both ways.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace loom::core {

using MatX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatX2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;
using MatX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatX4i = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
using MatX6 = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>;

// Dense index <-> mesh vertex index (the Surface_mesh vertex's idx()).
struct IndexMap {
  std::vector<std::uint32_t> to_mesh;  // n entries: dense i -> mesh vertex index
  std::vector<int> to_dense;           // (max mesh index + 1) entries: -1 where no vertex
};

// On a mesh with seams (core::ClothMesh) the rows are world nodes: the material vertices of one
// node share a row (index.to_dense maps each of them to it, index.to_mesh names the first), and
// since a node has one material point per panel side, the faces carry their corners' material
// coordinates in `face_u`; `u` then holds the first vertex's point (an ordering hint only).
// Without seams rows are vertices and face_u is empty.
struct MeshArrays {
  MatX3 x;        // n x 3 world positions (m)
  MatX3 x0;       // n x 3 start-of-step positions (m)
  MatX3 v;        // n x 3 velocities (m/s)
  MatX2 u;        // n x 2 material coordinates (m)
  MatX3i faces;   // m x 3 dense vertex indices, counter-clockwise in u
  // h x 4 bending hinges, one per interior edge: (e0, e1, a, b) with edge e0-e1, `a` the
  // opposite vertex of the face in which the edge runs e0 -> e1, `b` that of the other face.
  MatX4i hinges;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> hinge_faces;  // h x 2: (face of a, face of b)
  std::vector<std::uint8_t> boundary;  // n: 1 when the vertex lies on the mesh boundary
  std::vector<std::uint8_t> pinned;    // n: 1 when the vertex is pinned (a hard handle)
  MatX6 face_u;   // m x 6 corner material coordinates (u0 v0 u1 v1 u2 v2) with seams, else empty
  IndexMap index;

  int num_vertices() const { return static_cast<int>(x.rows()); }
  int num_faces() const { return static_cast<int>(faces.rows()); }
};

}  // namespace loom::core
