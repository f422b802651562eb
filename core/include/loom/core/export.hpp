#pragma once
// Array export for physics and import back onto the mesh. CGAL-free header.
#include "loom/core/mesh_arrays.hpp"

namespace loom::core {

class ClothMesh;

// Dense arrays of the mesh: positions, velocities, material coordinates, triangles, hinges,
// boundary and pinned flags, and the index map. The mesh must have no deleted elements
// pending (call collect_garbage first) or the dense order skips them consistently.
MeshArrays export_arrays(const ClothMesh& mesh);

// Writes x, x0 and v of `arrays` back onto the mesh through `arrays.index`. Throws
// loom::Error when the index map does not match the mesh (a remesh happened in between).
void import_arrays(ClothMesh& mesh, const MeshArrays& arrays);

}  // namespace loom::core
