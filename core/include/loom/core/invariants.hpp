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
  // Material points of the vertices kept (pinned or preserved) when the reference is taken, before
  // make_reference marks the corners (a later reference of the same mesh lists them too).
  std::vector<Eigen::Vector2d> pinned_u;
  // Boundary polyline in u: its segments, and its corners (where the boundary turns, decided
  // exactly), which must survive every operation.
  std::vector<std::array<Eigen::Vector2d, 2>> boundary_segments;
  std::vector<Eigen::Vector2d> boundary_corners;
  // Tolerances: relative to the reference area, and to the material bounding-box diagonal.
  double area_rel_tolerance = 1e-9;
  double boundary_rel_tolerance = 1e-12;
  double bbox_diagonal = 0.0;
};

// Takes the reference of `mesh` and marks each of its boundary corners preserved on the mesh.
// A corner is a boundary vertex that its two boundary neighbours are not exactly collinear with
// (CGAL's orientation predicate on u, the neighbours of the mesh as it is now). Remeshing never
// collapses or moves a preserved vertex, so every corner listed here survives by construction,
// whatever its later neighbours: the rounded midpoints of split boundary edges can be exactly
// collinear with a vertex that is a corner only by rounding (a diagonal boundary), and the
// operations' own collinearity test would then let a collapse remove it. The flag is carried by
// collapses and checkpoints like a handle's; releasing a handle clears it on that handle's
// vertices.
InvariantReference make_reference(ClothMesh& mesh);
// Marks preserved again every vertex at one of the reference's boundary corners (exact material
// point): for callers that clear `preserved` on vertices (a released handle) before remeshing.
// Returns how many vertices it marked that were not marked.
long mark_reference_corners(ClothMesh& mesh, const InvariantReference& ref);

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
//   boundary_moved, boundary_corner_missing, pinned_vertex_missing,
//   and on meshes with seams (cloth_mesh.hpp): seam_partner, seam_orientation, seam_open,
//   seam_vertex, seam_index
InvariantReport check_invariants(const ClothMesh& mesh,
                                 const InvariantReference* reference = nullptr);

}  // namespace loom::core
