#pragma once
// A triangle soup: the neutral form every mesh source (OBJ file, sheet generator) produces
// before it becomes a ClothMesh. Validation of a soup names each defect with its element ids
// (and OBJ line numbers when the soup came from a file). CGAL-free header.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "loom/core/violation.hpp"

namespace loom::core {

class ClothMesh;

struct TriangleSoup {
  std::vector<Eigen::Vector3d> x;        // world positions (m)
  std::vector<Eigen::Vector2d> u;        // material coordinates (m), one per vertex
  std::vector<std::array<int, 3>> tris;  // counter-clockwise in u
  std::vector<int> tri_line;             // source line per triangle (0 when generated)
  std::vector<int> x_line;               // source line per vertex (empty or 0 when generated)
  // Seams: per vertex, its world node (an OBJ file's `v` index) when several vertices (material
  // points of different panels) are one world point; empty: every vertex is its own world point.
  std::vector<int> node;
  std::string source;                    // file name, or a description of the generator
};

// Seam defects (with `node`): vertices of one node at different world points (seam_open); a
// world edge used by more than two faces, or by a sewn pair and an interior edge
// (seam_non_manifold); two panels sewn with opposite orientations, walking the shared edge the
// same way (seam_orientation); a node glued at an interior point of a panel, or at a boundary
// vertex with no sewn edge (seam_vertex: the panels touch at a point only).
// Every defect that keeps the soup from being a cloth: index out of range, repeated vertex,
// isolated vertex, non-manifold edge or vertex, inconsistent orientation, inverted or degenerate
// material triangle (decided by CGAL's exact orientation predicate), non-finite values.
std::vector<Violation> validate_soup(const TriangleSoup& soup);

// Builds the mesh; throws loom::MeshError listing every violation when the soup is invalid.
ClothMesh build_cloth_mesh(const TriangleSoup& soup);

// "face 12 (line 40)" or "face 12" for generated soups.
std::string face_where(const TriangleSoup& soup, int tri);
// "vertex 3 (file.obj:7)" or "vertex 3" for generated soups.
std::string vertex_where(const TriangleSoup& soup, int v);

}  // namespace loom::core
