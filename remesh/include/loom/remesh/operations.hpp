#pragma once
#include <limits>
// The operations layer (METHOD.md §3): split, flip and collapse on a core::ClothMesh. Every
// operation goes through MeshOperations, which decides legality with CGAL's exact orientation
// predicate on material coordinates, returns a status when it refuses (never throws for that)
// and carries attributes through one AttributeTransfer policy. Includes the CGAL mesh header:
// include it only from the few remesh .cpp files and the remesh CLI.
#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "loom/core/cloth_mesh.hpp"
#include "loom/remesh/params.hpp"
#include "loom/remesh/size_spec.hpp"

namespace loom::remesh {

enum class OpStatus {
  Done,
  BoundaryEdge,        // flip: boundary edges are never flipped
  DuplicateEdge,       // flip: the new diagonal already exists
  Inverted,            // a new or changed material triangle would not be positively oriented
  Pinned,              // collapse or relocation: the vertex is pinned or preserved (a handle's,
                       // or a boundary corner marked by core::make_reference)
  BoundaryVertex,      // collapse: a boundary vertex may only move along a boundary edge
  BoundaryCorner,      // collapse: the removed boundary vertex is a corner of the boundary
  LinkCondition,       // collapse: the result would not be a 2-manifold
  LowAspect,           // collapse: a changed triangle's aspect 12√3A/P² < aspect_min;
                       // relocate and quality swap: the material aspect would fall below it
  EdgeTooLong,         // collapse: a new edge has size > 1 - α; flip: the new diagonal has
                       // size > 1 and the edge it replaces <= 1; relocate: an edge > 1
  Removed,             // the element no longer exists
  NoImprovement,       // relocate: the move would not improve the worst metric angle
  OutsideStar,         // relocate: the target lies outside the vertex's star
  WorldDeviation,      // relocate: the world surface would move by more than
                       // improve.max_world_deviation; flip: by more than
                       // flip_max_world_deviation (flip_world_deviation); collapse: by more
                       // than collapse_max_world_deviation (collapse_world_deviation)
  StrainChange,        // relocate: a new face's principal stretch would leave the old star's
                       // range by more than improve.max_strain_change
  Seam,                // collapse or relocation: the vertex lies on a seam (a shared world node,
                       // core::ClothMesh): removing or moving it would open the seam
};
const char* to_string(OpStatus s);

// How attributes cross an operation (the single transfer policy).
//   split: u midpoint; x, x0, v means of the endpoints; vertex sizing the mean of the two parents
//          or, when `metric` is set (static remeshing), the analytic field at the new u; the
//          new faces take their parent's face sizing; the new vertex is not pinned.
//   collapse: the surviving vertex keeps its u, x, x0, v, sizing and pin; with
//          `conserve_momentum` the velocities of the vertices around the removed one are
//          shifted so that total momentum (lumped masses, density 1) is unchanged.
struct AttributeTransfer {
  MetricField metric;            // optional analytic sizing field (static remeshing)
  bool conserve_momentum = false;
};

struct SplitResult {
  OpStatus status = OpStatus::Removed;
  core::VertexId vertex;         // the new midpoint vertex
  core::VertexId partner;        // a sewn edge's: the new vertex of its partner (same node), else null
};

struct CollapseResult {
  OpStatus status = OpStatus::Removed;
  core::VertexId survivor;       // the kept vertex (carries the attributes of target(h))
  core::VertexId partner;        // a collapse along a seam: the survivor on the other side, else null
};

class MeshOperations {
 public:
  MeshOperations(core::ClothMesh& mesh, const RemeshParams& params, AttributeTransfer transfer = {});

  // The sewn partner (a face-side halfedge) of edge e, or null when e is not sewn.
  core::HalfedgeId sewn_partner(core::EdgeId e) const;

  core::ClothMesh& mesh() { return mesh_; }
  const core::ClothMesh& mesh() const { return mesh_; }
  const RemeshParams& params() const { return params_; }
  const AttributeTransfer& transfer() const { return transfer_; }

  // Metric size of edge (a, b): sqrt(u_abᵀ M̄ u_ab), M̄ the mean of the vertex tensors (§2).
  double edge_size(core::VertexId a, core::VertexId b) const;
  double edge_size(core::HalfedgeId h) const;

  // Splits the edge at its midpoint; both adjacent faces are split in two. Refused (Inverted)
  // when the rounded midpoint would make a new triangle non-positive (exact predicate). A sewn
  // edge (core::ClothMesh seams) is split together with its partner, at its own material
  // midpoint and the same world point: both new vertices share a new node and the four halves
  // are sewn; refused unless both splits are legal.
  SplitResult split(core::EdgeId e);
  // Anisotropic Delaunay test with hysteresis ε (METHOD.md §3): true when the edge should flip.
  // False for boundary edges.
  bool should_flip(core::EdgeId e) const;
  // Flips the edge when legal (interior, new diagonal absent, both new triangles positively
  // oriented in u by the exact predicate). With the size guard on (guard_flip_sizes), a valid
  // edge, size <= 1, is also never replaced by a new diagonal (k, l) of size > 1 (EdgeTooLong):
  // a flip then never adds an edge longer than 1, and on a mesh whose edges are all <= 1 keeps
  // them so. A flip that would move the world surface by more than flip_max_world_deviation x
  // the quad's mean world side is refused (WorldDeviation). Does not look at the Delaunay test.
  OpStatus flip(core::EdgeId e);
  // The legality checks of flip() without changing the mesh.
  OpStatus can_flip(core::EdgeId e) const;
  // For an interior edge (i, j) with apexes k and l whose quad is strictly convex in u: the
  // distance (m) between the world surfaces before and after the flip at the diagonals' crossing
  // point in material space, where the two piecewise-linear surfaces differ most (they agree at
  // the four corners), divided by the mean world length of the quad's four sides. 0 for a
  // planar quad whatever its shape.
  double flip_world_deviation(core::EdgeId e) const;
  // The flip size guard (off at construction). The remesher turns it on once its split loop has
  // made every edge <= 1: while edges > 1 remain, unguarded flips let the split loop converge on
  // fields that change fast across a few edges; after it, guarded flips keep every edge <= 1.
  void guard_flip_sizes(bool on) { flip_size_guard_ = on; }
  bool flip_sizes_guarded() const { return flip_size_guard_; }
  // Collapses source(h) into target(h) when legal (METHOD.md §3 collapse rules). A vertex on a
  // seam goes only along its seam (h a sewn edge), together with its partner on the other side
  // into the partner of target(h): both collapses legal, their one-rings disjoint, the node of
  // exactly these two vertices; Seam otherwise. The sewn edges around a collapse stay sewn.
  CollapseResult collapse(core::HalfedgeId h);
  OpStatus can_collapse(core::HalfedgeId h) const;
  // For collapsing source(h) = v0 into target(h) = v1: the largest distance (m) between the world
  // surfaces of v0's star before and after (v0 replaced by v1), taken at the vertices of the two
  // triangulations' common refinement where they can differ (v0's material point, and the
  // crossings of old spokes v0-w with new spokes v1-w'), divided by the mean world length of
  // v0's spokes. 0 when the star is planar in the world and mapped affinely from u.
  double collapse_world_deviation(core::HalfedgeId h) const;
  // A necessary condition of can_collapse(h) == Done, much cheaper (no link condition, no
  // orientation or aspect tests): every edge the collapse would create is at most
  // 1 - collapse_hysteresis in the metric. For loops that try every edge; false means the
  // collapse would be refused (the refusal's reason is can_collapse's).
  bool collapse_sizes_ok(core::HalfedgeId h) const;
  // Vertex relocation (issue 16): moves an unpinned vertex to material point `u`. An interior
  // vertex moves anywhere in its star; a boundary vertex only along its boundary segment (its two
  // boundary neighbours and it exactly collinear, else BoundaryCorner; `u` is projected onto the
  // segment and must fall strictly inside it, else OutsideStar). Refused when a triangle around
  // it would not be positive (exact predicate), an edge around it would get size > 1, the star's
  // smallest material aspect would fall below min(floor, its value before) (LowAspect; floor =
  // aspect_floor(sizing(v), aspect_min)), or the move improves neither that (a star below the
  // floor rising) nor the star's smallest metric angle by more than improve.smooth_min_gain_deg,
  // angles at forced corners left out (NoImprovement; forced_corner), or the star's world
  // surface would move by more than improve.max_world_deviation of its mean world edge length
  // (WorldDeviation; star_world_deviation), or the principal stretches of the new faces would
  // leave the old faces' range (star_stretch_range) by more than what is left of
  // improve.max_strain_change around v (StrainChange): each accepted move charges its widening
  // of the range to v and its neighbours, and a move is refused when the largest charge among
  // them plus its own widening exceeds the bound, so repeated moves (smoothing sweeps) cannot
  // compound it within one MeshOperations' lifetime (the remesher's; the trial copy of a corner
  // split has its own, fresh budget). x, x0, v and the vertex sizing (or the analytic
  // metric, when the transfer has one) are interpolated linearly in the old star triangle
  // containing u.
  OpStatus relocate(core::VertexId v, const Eigen::Vector2d& u);

  // The relocation's world-deviation measure (WorldDeviation above): the largest distance (m)
  // between the world maps u -> x of v's star before and after moving v to material point u_new
  // and world point x_new, at the same material points (the vertices of the two triangulations'
  // common refinement, as in collapse_world_deviation). A vertex sliding in its star along a
  // cloth mapped affinely from u changes nothing; one sliding across a fold does, even where
  // the folded surface passes near its new position.
  double star_world_deviation(core::VertexId v, const Eigen::Vector2d& u_new, const Eigen::Vector3d& x_new) const;
  double star_mean_edge(core::VertexId v) const;
  // The smallest and largest principal stretch (singular values of the world-against-material
  // deformation gradient) over the faces of v's star, with v at material point u and world point
  // x (its own place when both are omitted).
  std::pair<double, double> star_stretch_range(core::VertexId v) const;
  std::pair<double, double> star_stretch_range(core::VertexId v, const Eigen::Vector2d& u,
                                               const Eigen::Vector3d& x) const;

  // Calls of flip() and collapse() refused for WorldDeviation since construction (the remesher
  // reports them: RemeshStats::world_refused_flips, world_refused_collapses).
  long world_refused_flips() const { return world_refused_flips_; }
  long world_refused_collapses() const { return world_refused_collapses_; }

 private:
  // One edge's split (split() handles seams); with check_only, only its legality, unchanged.
  SplitResult split_one(core::EdgeId e, bool check_only);
  // One collapse's legality and the collapse itself (collapse() handles seams).
  OpStatus can_collapse_one(core::HalfedgeId h) const;
  core::VertexId collapse_one(core::HalfedgeId h);
  // For a collapse of seam vertex source(h) along its sewn edge: the halfedge v0' -> v1' of the
  // partner edge, or null when the collapse cannot go along the seam.
  core::HalfedgeId seam_collapse_partner(core::HalfedgeId h) const;
  core::ClothMesh& mesh_;
  RemeshParams params_;
  AttributeTransfer transfer_;
  bool flip_size_guard_ = false;
  long world_refused_flips_ = 0, world_refused_collapses_ = 0;
  // Per vertex index: the widening of the stretch range that accepted relocations have caused
  // in faces around it since construction (relocate's StrainChange budget).
  std::vector<double> strain_drift_;
  double strain_drift(core::VertexId v) const;
};

// Largest cosine of the angles of the triangle (a, b, c) measured in the metric M (1 when
// degenerate): the cosine of its smallest angle, for comparisons without acos.
double metric_max_cosine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                         const core::SizingTensor& M);
// The same over the angles at the corners k with skip[k] false (-1 when all are skipped).
double metric_max_cosine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                         const core::SizingTensor& M, const std::array<bool, 3>& skip);
// True for a boundary vertex with a single triangle (a corner of degree 2): that triangle's
// angle there is the boundary's own, which no operation can change (quality.hpp's "forced").
bool forced_corner(const core::Mesh& m, core::VertexId v);
// Smallest angle (rad) of the triangle (a, b, c) measured in the metric M (0 when degenerate).
double metric_min_angle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const core::SizingTensor& M);

// The material-space aspect floor the quality passes (relocation, quality swaps) keep for
// triangles sized by M: aspect_min when M's own anisotropy sqrt(λmin/λmax) is at least
// aspect_min (a tensor the dynamic sizing field can produce, METHOD.md §2), else 0: in a metric
// more anisotropic than that (a static target field), triangles that are good in the metric
// have a lower material aspect, and the metric decides.
double aspect_floor(const core::SizingTensor& M, double aspect_min);

// Material-space aspect ratio 12√3 A / P² of the triangle (a, b, c) (1 for equilateral).
double aspect_ratio(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c);

}  // namespace loom::remesh
