#pragma once
// Wavefront OBJ reading and writing for cloth meshes: `v x y z`, `vt u v`, `f a/ta b/tb c/tc`.
// Also accepted and ignored: comments, vn, o, g, s, usemtl, mtllib; `f a//na` and `f a/ta/na`.
// Faces with more than three vertices are rejected (Loom does not triangulate silently).
//
// A second dialect, ObjDialect::Arcsim, reads ARCSim 0.2.1 meshes
// (../shared/design/ARCSIM_FORMAT.md §7, §9.2-§9.3): its extra per-element lines go to ObjExtras,
// polygons are fan-triangulated as ARCSim does, and faces without vt take u = (x, y).
// CGAL-free header.
#include <Eigen/Core>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "loom/core/mesh_arrays.hpp"
#include "loom/core/soup.hpp"

namespace loom::core {

class ClothMesh;

// Which OBJ dialect parse_obj reads.
//   Loom:   the strict Loom dialect above (triangles only, all faces with vt or none).
//   Arcsim: ARCSim 0.2.1 meshes. Differences from Loom:
//     * also accepted: vl, ny, nv (and its older synonym vv), nl, e, ea, ed, el, tl/fl, ts/fs,
//       td/fd (stored in ObjExtras); vu and t are ignored like vn, o, g, s, usemtl, mtllib, l, vp;
//       any other keyword is still a ParseError;
//     * polygons with k > 3 corners become a fan of k - 2 triangles around the corner whose fan
//       has the largest smallest interior angle (world positions; the first such corner on ties;
//       winding kept). A tl/ts/td line after such a polygon applies to its last triangle only,
//       as in ARCSim, and adds a warning;
//     * a corner without a vt index uses its vertex's first vt if it has one, otherwise
//       u = (x, y) of the OBJ position (not the plane fit of the Loom dialect), so faces with and
//       without vt may be mixed;
//     * rejected with a ParseError: negative (relative) indices, a vertex used with two vt of
//       different coordinates (a seam: not supported yet), a vt used with two vertices, a vt used
//       by no face (when material coordinates are read), a world-degenerate (collinear)
//       triangle, a "last element" line (vl, ny, nv, nl, ea, ed, el, tl, ts, td) before any such
//       element or after a face created that kind of element implicitly (ARCSim would modify
//       the face's element), an `e` line for an edge that already exists or joins a vertex to
//       itself, a face naming a vertex twice, a negative tl;
//     * warned about (ObjExtras::warnings): tl/ts/td after a polygon, and a non-zero nv/vv when
//       material = true (ARCSim overwrites a cloth's velocities with the scene's). Warnings that
//       need the scene (ea/ed while plasticity is on) are the caller's: see ObjExtras.
//     With `material = false` (obstacles) vt indices are ignored and no material check is made;
//     everything else, including ObjExtras, is read the same way.
enum class ObjDialect { Loom, Arcsim };

struct ObjReadOptions {
  ObjDialect dialect = ObjDialect::Loom;
  // Material coordinates are `vt * uv_scale` (m per texture unit). Without `vt`, a flat mesh
  // takes its material coordinates from its own plane (world metres).
  double uv_scale = 1.0;
  // Ignore `vt` even when present and use the mesh's plane (Arcsim dialect: use u = (x, y)).
  bool ignore_vt = false;
  // A mesh without vt is flat when every vertex lies within this distance of the best plane,
  // relative to the bounding-box diagonal.
  double flat_tolerance = 1e-9;
  // Rigid obstacles have no material space: false skips material coordinates altogether (the
  // soup's `u` stays empty and vt is ignored).
  bool material = true;
};

// Per-element data of the Arcsim dialect that a TriangleSoup has no room for. Node and vertex
// mean the same thing here: soup vertex i is the i-th `v` line of the file (0-based). With the
// Loom dialect every field holds its default (the file has no such lines).
struct ObjExtras {
  // An edge given by an `e` line, with the ea/ed/el lines that followed it.
  struct Edge {
    int a = 0, b = 0;         // end vertices, 0-based, in the order of the `e` line
    double rest_angle = 0.0;  // ea: rest dihedral angle (rad)
    double damage = 0.0;      // ed: plastic damage
    int label = 0;            // el: non-zero makes a feature edge (never flipped, ends preserved)
    int line = 0;             // source line of the `e` line
  };

  // Per vertex (size = number of `v` lines):
  std::vector<int> node_label;                      // nl (0 by default)
  std::vector<Eigen::Vector3d> node_velocity;       // nv or vv (m/s, 0 by default)
  std::vector<Eigen::Vector3d> node_plastic;        // ny: plastic embedding (m); = x by default
  // Label of the vertex's material point: the vl of its first vt; a point made from (x, y) has
  // the vertex's nl as it was when the face was read (as in ARCSim). 0 with material = false.
  std::vector<int> vert_label;
  // Per output triangle (size = soup.tris.size(), in soup order):
  std::vector<int> face_label;                      // tl/fl: material index (0 by default)
  std::vector<Eigen::Matrix2d> face_plastic_curvature;  // ts/fs "S00 S01 S10 S11" (1/m); 0 default
  std::vector<double> face_damage;                  // td/fd: plastic damage
  // Only the edges given by `e` lines, in file order (faces create the others implicitly).
  std::vector<Edge> edges;
  // True when the file sets any plastic state: a non-zero ts, td or ed, or a ny differing from
  // its v. (Non-zero ea is visible in `edges`.)
  bool has_plastic_data = false;
  // Input that ARCSim 0.2.1 accepts but probably does not do what the author meant, one
  // "file:line: ..." message each (the reader never prints; the caller decides).
  std::vector<std::string> warnings;
};

// Parses an OBJ stream into a soup. Throws loom::ParseError (file:line) for malformed lines,
// indices out of range, non-finite numbers, non-triangle faces, a mix of faces with and without
// vt, an empty file. Seams (Loom dialect): a `v` used with vt of k different coordinates is k
// soup vertices of one world node; the first keeps the `v` index, the others follow all `v` in
// the order of their smallest vt index, and `soup.node` names each vertex's `v` (empty when no
// `v` has two material points). With the Arcsim dialect the rules of ObjDialect apply instead
// (it still rejects seams). `extras`, when given, is overwritten (see ObjExtras).
TriangleSoup parse_obj(std::istream& in, const std::string& name, const ObjReadOptions& opt = {},
                       ObjExtras* extras = nullptr);
TriangleSoup read_obj_soup(const std::string& path, const ObjReadOptions& opt = {},
                           ObjExtras* extras = nullptr);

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
// With seams (mesh_arrays.hpp): rows of x are world nodes and face_u (m x 6) gives each face's
// corners' material coordinates: one `vt` per face corner (equal ones read back as one point).
void write_obj(const MatX3& x, const MatX6& face_u, const MatX3i& faces, const std::string& path, double uv_scale = 1.0);

namespace detail {
// The Arcsim dialect of parse_obj (obj_arcsim.cpp); call parse_obj instead.
TriangleSoup parse_obj_arcsim(std::istream& in, const std::string& name, const ObjReadOptions& opt,
                              ObjExtras* extras);
// A finite number that is the whole token, else ParseError(file, line).
double parse_obj_number(const std::string& tok, const std::string& file, int line);
// The whitespace-separated tokens of a line.
std::vector<std::string> obj_tokens(const std::string& line);
// The UTF-8 byte-order mark some editors put at the start of a file; both dialects skip it.
extern const std::string utf8_bom;
}  // namespace detail

// Atomically writes `text` to `path` (temporary file beside it, then rename).
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace loom::core
