#pragma once
// The invariant checker (METHOD.md §8): one function returning every violation with element
// ids. Remeshing operations, the remesher and the simulation loop run it; tests build each
// violation on purpose. CGAL-free header.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "loom/core/violation.hpp"

namespace loom::core {

class ClothMesh;

// What must not change while a cloth is remeshed: taken from the mesh before remeshing.
struct InvariantReference {
  long euler_characteristic = 0;  // V - E + F
  int boundary_loops = 0;
  double material_area = 0.0;     // m^2
  std::vector<Eigen::Vector2d> pinned_u;  // material points of pinned or preserved vertices
  // Boundary polyline in u: its segments, and its corners (where the boundary turns, decided
  // exactly), which must survive every operation.
  std::vector<std::array<Eigen::Vector2d, 2>> boundary_segments;
  std::vector<Eigen::Vector2d> boundary_corners;
  // Tolerances: relative to the reference area, and to the material bounding-box diagonal.
  double area_rel_tolerance = 1e-9;
  double boundary_rel_tolerance = 1e-12;
  double bbox_diagonal = 0.0;
};

InvariantReference make_reference(const ClothMesh& mesh);

struct InvariantReport {
  std::vector<Violation> violations;
  long euler_characteristic = 0;
  int boundary_loops = 0;
  int components = 0;
  double material_area = 0.0;
  bool ok() const { return violations.empty(); }
};

// Checks the halfedge structure (pointer consistency, triangular faces, orientation), duplicate
// edges, non-manifold vertices, non-finite attributes, and every material triangle positively
// oriented by CGAL's exact orientation predicate; with a reference also the Euler
// characteristic, boundary-loop count, total material area, the boundary polyline and the
// pinned vertices. Violation kinds (stable names read by scripts):
//   invalid_halfedge, non_triangle_face, inconsistent_orientation, duplicate_edge,
//   non_manifold_vertex, isolated_vertex, non_finite_value, inverted_material_triangle,
//   degenerate_material_triangle, euler_characteristic, boundary_loops, material_area,
//   boundary_moved, boundary_corner_missing, pinned_vertex_missing
InvariantReport check_invariants(const ClothMesh& mesh,
                                 const InvariantReference* reference = nullptr);

}  // namespace loom::core
