#pragma once
// The remesher (METHOD.md §3): flip pass, split loop in decreasing size, collapse loop, with
// caps against cycling: a loop that reaches its cap with work left throws RemeshError naming the
// loop, the cap and the parameter that raises it (flip_round_factor, split_rounds_max,
// collapse_rounds_max). Refuses up front (RemeshError) a remesh whose estimated triangle count
// exceeds max_faces (face_estimate.hpp), and stops the split loop if the mesh grows past it. Deterministic: candidates are ordered by size and then by vertex
// indices (never by address), so the same input gives the same mesh, bit for bit.
//
// Split loop: each invalid edge is split at its midpoint, except that when a triangle on it has
// an edge that is valid by its endpoints' tensors but longer than split_redirect_size in the
// mean metric of the triangle's two other edges (no apex can make both valid), that edge is
// split first (where the tensors jump; without it the loop cannot converge there).
//
// Quality passes (RemeshParams::improve, remesh/src/improve.hpp), after the collapse loop (in
// remesh_static always, in remesh() only with improve.dynamic): smoothing sweeps
// relocate the vertices of the worst elements in the metric (stars below smooth_below_deg
// statically, dynamic_below_deg in remesh()); corner splits then give a degree-2 boundary corner
// whose triangle still has a small metric angle a second triangle, smoothed in turn; worst-element
// collapses remove triangles still below collapse_below_deg or the aspect floor. Each
// relocation keeps every star triangle positive, every edge <= 1, and raises the star's
// smallest metric angle; each sweep is followed by Delaunay flips. Then quality swaps flip edges whose two triangles'
// smallest metric angle rises. A relocated vertex takes x, x0 and v interpolated in the old
// star at its new material point, so the cloth's surface moves only by that interpolation.
//
// Postcondition: when remesh() or remesh_static() returns, EVERY edge has size <= 1 in the metric
// (MeshOperations::edge_size, the mean of its endpoints' sizing tensors, as measure_quality
// reports it). The split loop ends only when no edge is > 1 (else it throws); after it, no
// operation creates one: a collapse keeps new edges <= 1 - α, a split halves one, a flip (size guard on from here,
// MeshOperations::guard_flip_sizes) never replaces an edge <= 1 by one > 1, a relocation refuses
// edges > 1, and vertex tensors do not change. The remesher checks this before it returns and
// throws RemeshError if it does not hold (a bug).
// CGAL-free header.
#include "loom/remesh/params.hpp"
#include "loom/remesh/size_spec.hpp"
#include "loom/remesh/sizing_field.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::remesh {

struct RemeshStats {
  long splits = 0;
  long split_redirects = 0;         // splits of a valid edge of an invalid edge's triangle
                                    // (RemeshParams::split_redirect_size), counted in splits
  long flips = 0;
  long collapses = 0;
  long relocations = 0;             // vertex moves of the smoothing pass (RemeshParams::improve)
  long quality_swaps = 0;           // flips of the final quality swap pass
  long corner_splits = 0;           // splits of the quality passes at forced corners
                                    // (ImproveParams::corner_split_below_deg), not in splits
  long worst_collapses = 0;         // collapses of the quality passes (collapse_below_deg), not
                                    // in collapses
  // Flip and collapse attempts refused because they would move the world surface too far
  // (RemeshParams::flip_max_world_deviation, collapse_max_world_deviation), in the remesher's
  // loops and its quality passes (not in the trial copies of corner splits).
  long world_refused_flips = 0;
  long world_refused_collapses = 0;
  double improve_seconds = 0;       // wall time of smoothing and quality swaps
  double relocation_world_max = 0;  // largest world displacement of a relocated vertex (m)
  int split_rounds = 0;
  int collapse_rounds = 0;
  double estimated_faces = 0;       // the up-front estimate of the triangle count (face_estimate.hpp)
  bool split_converged = false;     // no edge of size > 1 left (always true on return)
  long invalid_edges_left = 0;      // edges of size > 1 when the split loop hit split_rounds_max
                                    // or the final postcondition check failed (0 on return)
  SizingStats sizing;               // what drove the sizing field (dynamic remeshing only)
  bool collapse_converged = false;  // no legal collapse left when the loop ended
  // Loop bounds that were hit (the mesh stays valid; callers report them): flip loops stopped by
  // flip_round_factor x #vertices rounds with edges still wanting to flip, and the collapses
  // still legal when the collapse loop stopped at collapse_rounds_max.
  long flip_caps = 0;
  long collapses_left = 0;
  bool hit_bounds() const { return flip_caps > 0 || collapses_left > 0; }
  long operations() const { return splits + flips + collapses; }
};

// Dynamic remeshing: computes the sizing field (compute_sizing) and remeshes to it.
RemeshStats remesh(core::ClothMesh& mesh, const RemeshParams& params, const SizingContext& ctx = {});
// Static remeshing to an analytic field: every vertex (old and new) takes metric(u) as its
// sizing tensor, unclamped (the field is the target).
RemeshStats remesh_static(core::ClothMesh& mesh, const RemeshParams& params, const MetricField& metric);
// Sets each vertex's sizing to metric(u).
void apply_metric(core::ClothMesh& mesh, const MetricField& metric);

}  // namespace loom::remesh
