#pragma once
// An exact binary image of a ClothMesh for checkpoints (`loom run --resume`): the halfedge
// connectivity in index order (every vertex's, halfedge's and face's links) and every loom:
// property bit for bit. Reading it back gives a mesh whose element indices, traversal orders
// and attributes equal the original's, so a resumed simulation takes the same decisions as one
// that never stopped. A mesh with removed elements is compacted (collect_garbage) first.
// CGAL-free header.
#include <iosfwd>
#include <string>

namespace loom::core {

class ClothMesh;

// Appends the image to `out`. Compacts `mesh` first when it holds removed elements (its indices
// then change) and returns true in that case.
bool write_mesh_image(ClothMesh& mesh, std::ostream& out);
// Reads one image written by write_mesh_image into `mesh` (replacing its contents). Throws
// loom::ParseError naming `source` and what is inconsistent (truncated data, an index out of
// range, a face whose halfedge cycle is not a triangle).
void read_mesh_image(std::istream& in, ClothMesh& mesh, const std::string& source);

}  // namespace loom::core
