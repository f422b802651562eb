#pragma once
// Quality passes run by the remesher after its collapse loop (issue 16): smoothing by vertex
// relocation over the worst elements, then a final quality edge swap. Private to remesh/src
// (includes the CGAL mesh through operations.hpp).
#include "loom/remesh/operations.hpp"
#include "loom/remesh/params.hpp"

namespace loom::remesh {

struct ImproveStats {
  long relocations = 0;         // vertex moves accepted
  long quality_swaps = 0;       // edges flipped by the quality swap pass
  long flips = 0;               // Delaunay flips after smoothing sweeps
  long flip_caps = 0;           // flip loops that hit their bound (RemeshStats::flip_caps)
  double world_displacement_max = 0;  // largest |x_new - x_old| of a relocated vertex (m)
};

// The target of one relocation of interior or boundary vertex v: the mean over its star
// triangles (v, p, q) of the apex that makes (p, q, apex) equilateral in the triangle's mean
// metric, on v's side of p-q (the "ideal point" of each link edge). A boundary vertex's target
// is projected onto its boundary segment by relocate(). Returns false for an isolated vertex or
// a degenerate metric.
bool ideal_point(const core::ClothMesh& mesh, core::VertexId v, Eigen::Vector2d& target);

// Smoothing sweeps (ImproveParams::smooth_*): in each sweep the vertices whose star has a
// triangle below the aspect floor in material space (aspect_floor, worst first), then those whose star has a metric
// angle below smooth_below_deg (worst first; ties by index), try the ideal point, then the
// centroid of their neighbours, each with smooth_backtracks halvings; a sweep that moves
// vertices is followed by Delaunay flips of their faces (`flip` is the remesher's flip loop).
// Stops early when a sweep moves nothing.
using FlipLoop = long (*)(MeshOperations& ops, std::vector<core::FaceId> active, long& caps);
void smooth_vertices(MeshOperations& ops, const ImproveParams& p, FlipLoop flip, ImproveStats& st);

// The rise of the smallest metric angle (rad) of the two triangles on interior edge e if it were
// flipped (each triangle in the mean of its vertices' tensors); -inf when the flip is illegal or
// would make the pair's smallest material aspect fall below min(floor, its value before), floor
// = aspect_floor of the four vertices' mean tensor.
double swap_gain(const MeshOperations& ops, core::EdgeId e);

// Quality swap sweeps (ImproveParams::swap_*): each sweep flips, in order of decreasing gain
// (ties by vertex indices), independent interior edges (no shared face) whose swap_gain exceeds
// swap_min_gain_deg, through MeshOperations::flip (the size guard is on). Stops when a sweep
// flips nothing.
void quality_swaps(MeshOperations& ops, const ImproveParams& p, ImproveStats& st);

}  // namespace loom::remesh
