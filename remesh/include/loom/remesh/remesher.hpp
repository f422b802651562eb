#pragma once
// The remesher (METHOD.md §3): flip pass, split loop in decreasing size, collapse loop, with
// caps against cycling. Deterministic: candidates are ordered by size and then by vertex
// indices (never by address), so the same input gives the same mesh, bit for bit.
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
  long flips = 0;
  long collapses = 0;
  long relocations = 0;             // vertex moves (research option relax_vertices)
  int split_rounds = 0;
  int collapse_rounds = 0;
  bool split_converged = false;     // no edge of size > 1 left
  long invalid_edges_left = 0;      // edges of size > 1 when the split loop hit split_rounds_max
  SizingStats sizing;               // what drove the sizing field (dynamic remeshing only)
  bool collapse_converged = false;  // a full pass found no legal collapse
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
