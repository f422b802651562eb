#pragma once
// The simulation state of one cloth as flat arrays (ipc-toolkit style): positions, velocities,
// lumped masses, triangles, rest data and hinges. Built from core::MeshArrays; the rest data is
// computed once per topology (after every remesh) by build_state / rebuild_rest_data.
// CGAL-free: physics only ever sees these arrays and the index map.
#include <Eigen/Core>
#include <vector>

#include "loom/core/mesh_arrays.hpp"
#include "loom/physics/params.hpp"

namespace loom::physics {

using core::MatX2;
using core::MatX3;
using core::MatX3i;
using core::MatX4i;

struct State {
  // ---- per vertex, n rows ----
  MatX3 x;                      // n x 3 world positions (m)
  MatX3 x0;                     // n x 3 start-of-step positions (m)
  MatX3 v;                      // n x 3 velocities (m/s)
  MatX2 u;                      // n x 2 material coordinates (m)
  Eigen::VectorXd mass;         // n lumped masses: Σ over incident faces of ρ A / 3 (kg), ρ = effective_density(material)
  std::vector<std::uint8_t> pinned;  // n: 1 for a hard pin (its DOFs are prescribed, not solved)

  // ---- per face, m rows ----
  MatX3i faces;                 // m x 3 vertex indices, counter-clockwise in u
  // m x 4 inverse rest matrices β = Dm^-1, row-major (β00, β01, β10, β11), Dm = [u1-u0, u2-u0]
  Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor> Dm_inv;
  Eigen::VectorXd rest_area;    // m material-space areas A = det(Dm)/2 > 0 (m^2)

  // ---- per interior edge (hinge), h rows ----
  // h x 4 (e0, e1, a, b): edge e0-e1, `a` opposite in the face where the edge runs e0 -> e1,
  // `b` opposite in the other face (core::MeshArrays convention).
  MatX4i hinges;
  Eigen::VectorXd hinge_rest_angle;   // h rest dihedral angles θ̄ (rad), 0 for a flat pattern
  // h bending weights |e|² / (2 (A1 + A2)) of METHOD.md §4 (dimensionless), material space
  Eigen::VectorXd hinge_weight;

  // Seams (core::MeshArrays): rows are world nodes and each face carries its corners' material
  // coordinates (m x 6); empty without seams, where u gives them. Use corner_u.
  core::MatX6 face_u;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> hinge_faces;  // h x 2 (face of a, face of b)

  Material material;            // the cloth's material
  core::IndexMap index;         // dense <-> mesh vertex index, carried for import_arrays
  long topology_version = 0;    // incremented whenever faces/hinges change (sparsity pattern key)
  // Incremented on every rebuild from the mesh (experiments' resync_from_mesh), also when
  // topology_version is kept: the key of what depends on u or x besides the pattern (the simplicial
  // LDLT's nested-dissection order, the multigrid hierarchy), so that those are rebuilt exactly
  // when a run resumed from a checkpoint rebuilds them.
  long rebuild_version = 0;

  int num_vertices() const { return static_cast<int>(x.rows()); }
  int num_faces() const { return static_cast<int>(faces.rows()); }
  int num_hinges() const { return static_cast<int>(hinges.rows()); }
};

// The material coordinates of corner k of face f: face_u with seams, else u of the corner's row.
inline Eigen::Vector2d corner_u(const State& s, int f, int k) {
  if (s.face_u.rows() > 0) return Eigen::Vector2d(s.face_u(f, 2 * k), s.face_u(f, 2 * k + 1));
  return s.u.row(s.faces(f, k)).transpose();
}

// Builds the state from exported mesh arrays and a material: copies x, x0, v, u, faces, hinges,
// pins and the index map, then computes the rest data. Throws MeshError naming the face when a
// material triangle has non-positive area, and the vertex when an input value is not finite.
// With `rest_angles_from_world`, θ̄ is the initial world dihedral angle instead of 0.
State build_state(const core::MeshArrays& arrays, const Material& material,
                  bool rest_angles_from_world = false);

// Recomputes β, A, masses and hinge weights from u, faces, hinges (after a topology change);
// bumps topology_version. Rest angles are set to 0 (or the world angles, see build_state).
void rebuild_rest_data(State& state, bool rest_angles_from_world = false);

// Copies x, x0 and v of the state back into mesh arrays with the same index map (for
// core::import_arrays). Throws loom::Error when the vertex count differs.
void copy_to_arrays(const State& state, core::MeshArrays& arrays);

// Total kinetic energy Σ m |v|²/2 (J).
double kinetic_energy(const State& state);
// Total linear momentum Σ m v (kg m/s).
Eigen::Vector3d momentum(const State& state);

}  // namespace loom::physics
