#pragma once
// Mesh arrays straight from a triangle soup (no CGAL): positions, material coordinates, faces,
// bending hinges and boundary flags, in the soup's vertex order. For physics tests, benchmarks
// and tools that do not need the halfedge mesh. The soup must be a valid oriented manifold
// (core::validate_soup); this throws MeshError for an edge shared by more than two faces or
// used twice in the same direction.
#include "loom/core/mesh_arrays.hpp"
#include "loom/core/soup.hpp"

namespace loom::physics {

core::MeshArrays arrays_from_soup(const core::TriangleSoup& soup);

}  // namespace loom::physics
