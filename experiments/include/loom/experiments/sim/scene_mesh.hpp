#pragma once
// From scene cloths to meshes: generated sheets or OBJ files, placed by their transform, with
// their initial velocity; and the vertices each handle selects. CGAL-free header (the mesh is
// only forward-declared; include loom/core/cloth_mesh.hpp in the .cpp that uses it).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "loom/experiments/scene.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::experiments {

// Deletes a ClothMesh where its type is complete, so holders need no CGAL headers.
struct ClothMeshDeleter {
  void operator()(core::ClothMesh* m) const;
};
using ClothMeshPtr = std::unique_ptr<core::ClothMesh, ClothMeshDeleter>;

// The mesh of cloth `c`: world x = transform(sheet or OBJ positions), u = sheet coordinates or
// vt * uv_scale (or the mesh plane when the OBJ has no vt), v = the cloth's velocity, x0 = x.
// Throws ParseError / MeshError / ConfigError with the cloth's key path.
// Calls check_cloth_size first.
ClothMeshPtr build_cloth(const ClothSpec& c, const std::string& key_path);

// The checks of build_cloth that need no mesh, for `loom validate` (which builds none): a
// generated sheet of more than the cloth's remesh.max_faces triangles (2 nx ny) is refused with
// ConfigError at `key_path`.sheet, before anything is allocated.
void check_cloth_size(const ClothSpec& c, const std::string& key_path);

// Mesh vertex indices selected by a handle: its `vertices` (initial ids, checked against the
// vertex count) and every vertex whose material coordinate lies inside its `region` (closed
// box); sorted, unique. Throws ConfigError (with `key_path`) for an id out of range or a
// selection that is empty.
std::vector<int> select_handle_vertices(const core::ClothMesh& mesh, const HandleSpec& h,
                                        const std::string& key_path);

// Every mesh vertex by its material point (exact coordinates), and one vertex's material point:
// handles follow their material points across remeshes, and with seams a world node's row in
// the physics arrays has several (one per panel side).
std::map<std::pair<double, double>, int> vertices_by_material_point(const core::ClothMesh& mesh);
Eigen::Vector2d material_point_of(const core::ClothMesh& mesh, int vertex);

// Sets the flags of handle vertex `vertex` (a mesh vertex index): pinned (a hard handle) and
// preserved (kept by remeshing; every handle vertex, hard or soft, until its handle is released).
void set_handle_vertex(core::ClothMesh& mesh, int vertex, bool pinned, bool preserved);

}  // namespace loom::experiments
