#pragma once
// Wavefront OBJ reading and writing for cloth meshes: `v x y z`, `vt u v`, `f a/ta b/tb c/tc`.
// Also accepted and ignored: comments, vn, o, g, s, usemtl, mtllib; `f a//na` and `f a/ta/na`.
// Faces with more than three vertices are rejected (Loom does not triangulate silently).
// CGAL-free header.
#include <iosfwd>
#include <optional>
#include <string>

#include "loom/core/mesh_arrays.hpp"
#include "loom/core/soup.hpp"

namespace loom::core {

class ClothMesh;

struct ObjReadOptions {
  // Material coordinates are `vt * uv_scale` (m per texture unit). Without `vt`, a flat mesh
  // takes its material coordinates from its own plane (world metres).
  double uv_scale = 1.0;
  // Ignore `vt` even when present and use the mesh's plane.
  bool ignore_vt = false;
  // A mesh without vt is flat when every vertex lies within this distance of the best plane,
  // relative to the bounding-box diagonal.
  double flat_tolerance = 1e-9;
  // Rigid obstacles have no material space: false skips material coordinates altogether (the
  // soup's `u` stays empty and vt is ignored).
  bool material = true;
};

// Parses an OBJ stream into a soup. Throws loom::ParseError (file:line) for malformed lines,
// indices out of range, non-finite numbers, non-triangle faces, seams (a vertex with two
// different vt), a mix of faces with and without vt, an empty file.
TriangleSoup parse_obj(std::istream& in, const std::string& name, const ObjReadOptions& opt = {});
TriangleSoup read_obj_soup(const std::string& path, const ObjReadOptions& opt = {});

// read_obj_soup + build_cloth_mesh (throws MeshError on invalid meshes).
ClothMesh read_obj(const std::string& path, const ObjReadOptions& opt = {});

// Writes v (world), vt (material coordinates / uv_scale) and f v/vt. Vertex order is the mesh's
// vertex order; the write is atomic (temporary file, then rename) so a crash never leaves a
// truncated frame. Throws loom::Error when the file cannot be written.
void write_obj(const ClothMesh& mesh, const std::string& path, double uv_scale = 1.0);
void write_obj(const ClothMesh& mesh, std::ostream& out, double uv_scale = 1.0);

// The same from flat arrays (x n x 3 world, u n x 2 material, faces m x 3 dense indices), e.g. a
// physics state that has no mesh of its own any more (a run's last good state). Atomic.
void write_obj(const MatX3& x, const MatX2& u, const MatX3i& faces, const std::string& path, double uv_scale = 1.0);

// Atomically writes `text` to `path` (temporary file beside it, then rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace loom::core
