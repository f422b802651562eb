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
  long corner_splits = 0;       // opposite edges of forced corners split (split_forced_corners)
  long worst_collapses = 0;     // collapses of collapse_worst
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
// triangle below the aspect floor in material space (aspect_floor, worst first), then those whose
// star has a metric angle below below_deg (smooth_below_deg or dynamic_below_deg; worst first,
// ties by index), try the ideal point, then the
// centroid of their neighbours, each with smooth_backtracks halvings; a sweep that moves
// vertices is followed by Delaunay flips of their faces (`flip` is the remesher's flip loop).
// Stops early when a sweep moves nothing. With `only`, the first sweep too takes only those
// vertices and their neighbours.
using FlipLoop = long (*)(MeshOperations& ops, std::vector<core::FaceId> active, long& caps);
void smooth_vertices(MeshOperations& ops, const ImproveParams& p, double below_deg, FlipLoop flip, ImproveStats& st,
                     const std::vector<core::VertexId>* only = nullptr);

// Corner splits (ImproveParams::corner_split_below_deg), after a first smoothing (which often
// fixes such a corner by moving its neighbours along the boundary), in vertex index order: for
// each forced corner (forced_corner) whose triangle has a metric angle below the threshold at
// one of its two other vertices, the triangle's interior edge is split (MeshOperations::split),
// the new vertex's faces go through the flip loop and the new vertex and its neighbours are
// smoothed (smooth_vertices with below_deg). This is done on a copy of the mesh, which replaces
// it only when the smallest metric angle over the faces touching the corner, the edge's ends,
// the two apexes and the new vertex rose by more than smooth_min_gain_deg: the split alone
// keeps the corner side's small angles and halves the far apex's angle. Does nothing when
// smooth_sweeps is 0.
void split_forced_corners(MeshOperations& ops, const ImproveParams& p, double below_deg, FlipLoop flip,
                          ImproveStats& st);

// The rise of the smallest metric angle (rad) of the two triangles on interior edge e if it were
// flipped (each triangle in the mean of its vertices' tensors); -inf when the flip is illegal or
// would make the pair's smallest material aspect fall below min(floor, its value before), floor
// = aspect_floor of the four vertices' mean tensor.
double swap_gain(const MeshOperations& ops, core::EdgeId e);

// The smallest metric angle (rad) around v0 after collapsing halfedge h (v0 = source, onto v1 =
// target): over the faces around v0 but the two on the edge, v0 replaced by v1 (tensor
// included), angles at forced corners left out as now; -inf when h cannot collapse
// (MeshOperations::can_collapse).
double collapse_min_angle(const MeshOperations& ops, core::HalfedgeId h);

// Worst-element collapses (ImproveParams::collapse_below_deg): the triangles below the aspect
// floor in material space (aspect_floor of their mean tensor), then those whose smallest metric
// angle is below the threshold, worst first (ties by index), each take, of the six collapses of
// their edges (each way) that are legal for `ops` (which refuses new triangles below
// aspect_min), the one that leaves the largest smallest metric angle over the faces around the
// removed vertex (collapse_min_angle), if that beats the smallest angle there now by more than
// smooth_min_gain_deg (for a face below the aspect floor: if it is not below min(that angle,
// collapse_below_deg)); the survivor's faces then go through the flip loop. Up to collapse_sweeps sweeps, until one collapses nothing. `ops`
// should be built with collapse_hysteresis 0 so that every new edge is at most 1 (not 1 - α).
void collapse_worst(MeshOperations& ops, const ImproveParams& p, FlipLoop flip, ImproveStats& st);

// Quality swap sweeps (ImproveParams::swap_*): each sweep flips, in order of decreasing gain
// (ties by vertex indices), independent interior edges (no shared face) whose swap_gain exceeds
// swap_min_gain_deg, through MeshOperations::flip (the size guard is on). Stops when a sweep
// flips nothing.
void quality_swaps(MeshOperations& ops, const ImproveParams& p, ImproveStats& st);

}  // namespace loom::remesh
