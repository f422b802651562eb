#pragma once
// Randomised operation sequences under the invariant checker (`loom fuzz`, and the randomized
// tests). CGAL-free header.
//
// What a run checks:
//   - after every performed operation, a local check of the touched star (the vertices the
//     operation created or changed and their one-rings): halfedge pointers, triangular faces,
//     one manifold fan per vertex with at most one border crossing, a boundary vertex's halfedge
//     on the border, no duplicate edges, finite attributes, every material triangle of those
//     fans positively oriented (exact predicate), boundary vertices on the reference boundary,
//     no reference boundary corner removed by a collapse, and the Euler characteristic from the
//     element counts;
//   - after every refused operation, that the mesh is unchanged: the element counts (live,
//     removed and allocated) and, bit for bit, the connectivity (next, prev, target, face of
//     every halfedge, the halfedge of every vertex and face) and every vertex and face attribute
//     (x, u, x0, v, pinned, preserved, sizing, face sizing) of the two endpoints' one-rings and
//     their faces, which is everything an operation on that edge reads or may write;
//   - core::check_invariants against core::make_reference(initial mesh) on the whole mesh every
//     `full_check_every` operations and after the last one.
// A run stops at the first violation.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "loom/core/invariants.hpp"
#include "loom/core/soup.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::remesh {

struct FuzzEvent;

// Operation choice: the run alternates a growing phase (mostly splits of edges the metric calls
// long) and a shrinking phase (mostly collapses of edges it calls short), with flips that favour
// edges failing the anisotropic Delaunay test, so that most attempts are legal and the face
// count oscillates within target × [1 - band, 1 + band] (never outside it: a split or collapse
// that could cross a limit becomes the other one). By default target × (1 - band) is the
// initial count, so the mesh never has fewer faces than it started with. A share of attempts
// (`wild_share`) is an unguided operation on a uniformly random edge, which probes the refusals.
struct FuzzOptions {
  long ops = 1000;               // operations attempted (refused ones count)
  std::uint64_t seed = 1;        // std::mt19937_64 seed; a run is deterministic for a seed
  double aspect_min = 0.05;      // collapse aspect floor used while fuzzing (material space)
  long target_faces = 0;         // face count to oscillate around (0: initial / (1 - band))
  double band = 0.2;             // grow to (1 + band) × target, shrink to (1 - band) × target
  // The metric (vertex sizing) the run installs: anisotropic, principal size metric_size × the
  // mean initial material edge length along metric_angle_deg, metric_anisotropy times smaller
  // across it. Collapses then also meet the edge_too_long rule.
  double metric_size = 4.0;
  double metric_anisotropy = 2.0;
  double metric_angle_deg = 30.0;
  int candidates = 6;            // edges sampled for each guided operation (>= 1)
  double flip_share = 0.3;       // share of guided attempts that are flips
  // Share of the other guided attempts that are vertex relocations (MeshOperations::relocate):
  // a random vertex moved part of the way to the centroid of its neighbours (boundary vertices
  // along their boundary segment); unguided ones aim at a random point around its one-ring.
  double relocate_share = 0.15;
  double counter_share = 0.1;    // share of guided non-flip attempts against the phase
  double wild_share = 0.1;       // share of attempts that are unguided (uniform kind and edge)
  long full_check_every = 1000;  // K: whole-mesh check every K operations (0: only at the end)
  // Test hook, called after every operation and before its check (tests corrupt the mesh here
  // to show the checks can fail). Empty in normal runs.
  std::function<void(core::ClothMesh&, const FuzzEvent&)> after_operation;
};

// What the test hook is told about one operation (element indices as in core::Mesh).
struct FuzzEvent {
  long op_index = 0;
  const char* kind = "";                // "split", "flip", "collapse" or "relocate"
  bool performed = false;
  std::size_t edge = 0;                 // the edge the operation was given
  std::vector<std::size_t> touched;     // performed: the vertices the local check starts from
};

// Attempts of one operation kind.
struct FuzzOpCounts {
  long performed = 0;
  long refused = 0;
};

struct FuzzResult {
  bool ok = true;
  long op_index = -1;          // the operation after which an invariant broke
  std::string op;              // "split", "flip", "collapse" or "relocate" (with the element)
  std::vector<core::Violation> violations;
  long splits = 0, flips = 0, collapses = 0, relocations = 0, refused = 0;  // performed per kind; refused in all
  long seam_splits = 0;        // of the splits, those of a sewn edge (both halves split together)
  long seam_collapses = 0;     // of the collapses, those along a seam (both sides together)
  FuzzOpCounts split, flip, collapse, relocate;           // per kind: performed and refused
  std::map<std::string, long> refused_by;  // "collapse:low_aspect" -> count (ordered map)
  long attempted = 0;          // operations attempted (== options.ops on a clean run)
  long wild = 0;               // of which unguided
  long phases = 0;             // growing and shrinking phases begun
  long faces_initial = 0, faces_min = 0, faces_max = 0, faces_final = 0, target_faces = 0;
  long local_checks = 0;       // touched-star checks (one per performed operation)
  long unchanged_checks = 0;   // refused operations compared before and after
  long full_checks = 0;        // whole-mesh core::check_invariants runs
  core::InvariantReport before, after;  // invariant reports of the first and last mesh
};

// Runs the operation sequence on `mesh` (its vertex sizing is replaced by the fuzz metric),
// checking as described at the top of this header. Throws loom::Error for invalid options
// (negative ops, band outside [0, 1), candidates < 1, a share outside [0, 1], non-positive
// metric sizes, negative full_check_every).
FuzzResult run_fuzz(core::ClothMesh& mesh, const FuzzOptions& opt);

// Named fuzz meshes, unit sheets refined until they have at least `min_faces` faces: "sheet",
// "hole" (one hole), "holes" (two holes), "two-components" (two disjoint sheets). Throws
// loom::Error for another name or min_faces < 1.
constexpr long kFuzzDefaultFaces = 10000;
core::TriangleSoup fuzz_mesh(const std::string& name, long min_faces = kFuzzDefaultFaces);
std::vector<std::string> fuzz_mesh_names();

}  // namespace loom::remesh
