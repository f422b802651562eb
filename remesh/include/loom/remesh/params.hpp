#pragma once
// Remeshing parameters (METHOD.md §2, §3) with their defaults and units. CGAL-free.
// Field list: visit(); read with core::read_params, written into every run's config.json.
#include "loom/core/format.hpp"
#include "loom/core/face_budget.hpp"
#include "loom/core/params_io.hpp"

namespace loom::remesh {

enum class Combine { Max, Sum };

// Which sizing criteria contribute (METHOD.md §2); an ablation switches any off.
struct SizingCriteria {
  bool curvature_dihedral = true;  // criterion 1(a): shape operator from dihedral angles
  bool curvature_normals = true;   // criterion 1(b): gradient of interpolated vertex normals
  bool compression = true;         // criterion 2
  bool velocity = true;            // criterion 3
  bool obstacle = true;            // criterion 4
};

struct SizingParams {
  SizingCriteria criteria;
  double refine_angle = 0.3;          // Δθ, rad
  double refine_compression = 0.005;  // c, m
  double refine_velocity = 0.5;       // Δv, m/s
  double size_min = 0.01;             // m
  double size_max = 0.2;              // m
  double aspect_min = 0.2;            // smallest eigenvalue ratio sqrt(λmin/λmax)
  Combine combine = Combine::Max;
  // Obstacles closer than this multiple of repulsion_thickness refine (criterion 4).
  double obstacle_distance_factor = 10.0;
};

// Quality improvement after the collapse loop (issue 16; remesher.hpp, "Quality passes").
struct ImproveParams {
  // Run the passes in dynamic remeshing (every frame of a simulation) too, with the smoothing
  // threshold dynamic_below_deg. Static remeshing (loom remesh, remesh_static) always runs them.
  // On by default since issue 16's third follow-up: with them every shipped scene meets the
  // issue's dynamic quality targets at every frame for 0.6-1.8% of the wall time
  // (docs/STUDIES.md, remesh_quality). What kept them off were contact stretch peaks, which came
  // from flips and collapses across unresolved folds (refused since: flip_max_world_deviation,
  // collapse_max_world_deviation) and from relocations that slid a vertex across a fold:
  // max_world_deviation then measured the distance to the nearest point of the old surface,
  // which such a slide keeps small (sphere_sweep peaked at 3.8 with the passes on, 1.9 off). It
  // measures the gap at the same material point now, and max_strain_change bounds the strain a
  // relocation may create.
  bool dynamic = true;
  // Smoothing: sweeps of vertex relocation (MeshOperations::relocate) over the vertices of the
  // worst elements, each sweep followed by the Delaunay flips. 0 turns smoothing off.
  int smooth_sweeps = 8;
  // A vertex is relocated when the smallest metric angle of its star is below this (static
  // remeshing).
  double smooth_below_deg = 40.0;
  // The same in dynamic remeshing (every frame of a simulation). Lower than smooth_below_deg:
  // the sizing field changes a little every frame, so at 40° about one vertex in two moved in
  // every frame of sphere_sweep (0.5 M relocations in 250 frames, 11% of the wall time); at 30°
  // only the stars that are bad move (docs/STUDIES.md, remesh_quality).
  double dynamic_below_deg = 30.0;
  // Corner splits, after smoothing: a forced corner (a boundary vertex of degree 2, whose one
  // triangle's angle is the boundary's own) whose triangle has another metric angle below this
  // gets its opposite (interior) edge split and the new vertex smoothed, so the corner is shared
  // by two triangles. Under a sheared metric a material right angle can measure well over 90°,
  // which leaves the triangle's two other angles small whatever its vertices' places on the
  // boundary. The split is tried on a copy and kept only when the smallest angle around it
  // rises (remesh/src/improve.hpp, split_forced_corners). 0 turns it off (as does
  // smooth_sweeps 0: the split alone changes no angle).
  double corner_split_below_deg = 25.0;
  // Worst-element collapses, after smoothing: a triangle whose smallest metric angle is still
  // below this, or whose material aspect is below the aspect floor, is removed by the collapse of
  // one of its edges (either way) that is legal with new edges at most 1 (no collapse
  // hysteresis, so every edge stays <= 1) and that raises the smallest metric angle around the
  // removed vertex (remesh/src/improve.hpp, collapse_worst). 0 turns it off.
  double collapse_below_deg = 20.0;
  // Sweeps of worst-element collapses (a collapse can leave a neighbour below the threshold).
  int collapse_sweeps = 3;
  // Each move tries its target, then points 1/2, 1/4, ... of the way there (this many halvings).
  int smooth_backtracks = 6;
  // A relocation must raise its star's smallest metric angle by more than this (a star below
  // the aspect floor rising is enough by itself), so that a remesh of a remeshed mesh finds
  // (almost) nothing left to move.
  double smooth_min_gain_deg = 0.25;
  // A relocation may move the cloth's world surface in the star by at most this fraction of the
  // star's mean world edge length (MeshOperations::star_world_deviation: the largest distance
  // between the old and the new world maps at the same material point): a vertex slides along
  // a flat or gently curved cloth but not across a fold. The measure was the distance to the
  // nearest point of the other surface until issue 16's third follow-up; that let a vertex slide
  // across a 150-degree fold (the folded surface passes near its new position) and compress the
  // faces that then straddle it to 0.79 of their material length.
  double max_world_deviation = 0.02;
  // A relocation may not create strain the cloth did not have: every principal stretch of the
  // new star's faces (world against material) lies within the range of the old star's, widened
  // by at most this much, counting what earlier moves charged to the vertex and its neighbours
  // (MeshOperations::relocate). It bounds each move and the sum of the moves, not what the
  // passes' flips add (they are bounded by their world gap): next to an unresolved 150-degree
  // fold, faces still reach 0.85-0.95 of their length with the passes (remesher_test). It is a
  // safety bound; the same-point gap above does most of the work. At 0.01 it refused moves the
  // quality targets need (worst-frame minimum metric angle 13.6-17.9° in five shipped scenes),
  // at 0.03 still some (15.9° in sphere_sweep_fast, 17.7° in box_sweep); at 0.1 every scene
  // meets them (docs/STUDIES.md, remesh_quality).
  double max_strain_change = 0.1;
  // Final quality edge swap: sweeps flipping interior edges whose two triangles' smallest
  // metric angle rises by more than swap_min_gain_deg (edge sizes guarded). 0 turns it off.
  int swap_sweeps = 2;
  double swap_min_gain_deg = 0.5;
};

struct RemeshParams {
  bool enabled = true;                 // remesh every frame (false: fixed mesh)
  // Refine once at the start to an isotropic size_min mesh, then keep it (ARCSim's
  // magic.fixed_high_res_mesh; the same as `loom run --uniform` for this cloth).
  bool uniform_once = false;
  SizingParams sizing;
  double edge_flip_threshold = 0.01;   // ε of the anisotropic Delaunay test
  double collapse_hysteresis = 0.1;    // α: new edges after a collapse have size <= 1 - α
  // A flip replaces the quad's world surface along one diagonal by the surface along the other.
  // Where the cloth is folded across the edge this changes its shape and cuts across the fold:
  // the new triangles are compressed in the world (0.53 at a 116° fold, whose flip then gave
  // a 22 N stretching force on a 0.07 g vertex and a one-step velocity of 122 m/s in a sphere
  // push scene). A flip is refused when the largest distance between the two surfaces (at the
  // diagonals' crossing point in material space) exceeds this fraction of the quad's mean world
  // side length: 0.05 is a hinge bent by about 39° in a symmetric quad, twice the curvature
  // criterion's refine_angle (0.3 rad), so resolved regions flip freely. A large value turns it
  // off; a flat sheet (static remeshing) is not affected.
  double flip_max_world_deviation = 0.05;
  // The same for a collapse (MeshOperations::collapse_world_deviation, over the removed
  // vertex's star, relative to its mean world spoke length). Collapses happen only where the
  // sizing field allows longer edges, where the cloth bends by well under refine_angle per new
  // edge, so this bound is looser; it refuses collapses across folds the field cannot resolve
  // (at size_min).
  double collapse_max_world_deviation = 0.1;
  // Loop bounds: a loop that reaches its bound with work left throws RemeshError naming it.
  double flip_round_factor = 3.0;      // flip rounds capped at this × #vertices
  int split_rounds_max = 64;           // split loop passes before giving up
  // Split redirect of the split loop (remesher.cpp, split_target): for an invalid edge e whose
  // triangle has an edge f = (p, q) that is valid by its endpoints' tensors but has size > this
  // in the mean metric of the triangle's two other edges, (M_p + M_q + 2 M_r) / 4, f is split
  // first. At 2 (the triangle inequality) no apex with r's tensor makes both other edges valid,
  // so splitting e alone would push the apex toward f round after round without converging
  // (where tensors jump, e.g. a boundary whose vertices have other tensors than those just
  // inside). Never acts on a constant field (f would be invalid itself); a large value turns
  // it off.
  double split_redirect_size = 2.0;
  int collapse_rounds_max = 64;        // collapse loop passes before giving up
  // Most triangles a remesh (and a generated sheet) may create: refused up front when the
  // estimate from the size field's metric area exceeds it, and during splitting when the mesh
  // grows past it (remesh/face_estimate.hpp).
  int max_faces = core::default_max_faces;
  bool conserve_momentum = false;      // correct velocities on collapse
  ImproveParams improve;               // smoothing and quality swaps after the collapse loop
};

template <class V>
void visit(V& v, SizingCriteria& c) {
  v.field("curvature_dihedral", c.curvature_dihedral, "curvature from dihedral angles (METHOD.md §2, 1a)");
  v.field("curvature_normals", c.curvature_normals, "curvature from vertex-normal gradients (§2, 1b)");
  v.field("compression", c.compression, "refine ahead of buckling (§2, 2)");
  v.field("velocity", c.velocity, "refine where velocity varies (§2, 3)");
  v.field("obstacle", c.obstacle, "refine near obstacles (§2, 4)");
}

template <class V>
void visit(V& v, SizingParams& p) {
  v.object("criteria", p.criteria, "sizing criteria switches");
  v.field("refine_angle", p.refine_angle, core::Range::positive(), "rad", "Δθ: normal turn allowed across an edge");
  v.field("refine_compression", p.refine_compression, core::Range::positive(), "m", "c: hidden buckle amplitude");
  v.field("refine_velocity", p.refine_velocity, core::Range::positive(), "m/s", "Δv: velocity change across an edge");
  v.field("size_min", p.size_min, core::Range::positive(), "m", "smallest edge length");
  v.field("size_max", p.size_max, core::Range::positive(), "m", "largest edge length");
  v.field("aspect_min", p.aspect_min, core::Range::open_closed(0, 1), "", "smallest allowed aspect ratio");
  v.choice("combine", p.combine, {{"max", Combine::Max}, {"sum", Combine::Sum}}, "tensor maximum or sum");
  v.field("obstacle_distance_factor", p.obstacle_distance_factor, core::Range::positive(), "",
          "obstacle refinement reach in multiples of repulsion_thickness");
  v.check(p.size_min <= p.size_max, "size_min",
          "size_min (" + num(p.size_min) + ") exceeds size_max (" + num(p.size_max) + ")");
}

template <class V>
void visit(V& v, ImproveParams& p) {
  v.field("dynamic", p.dynamic, "run the quality passes in every frame's remesh too");
  v.field("smooth_sweeps", p.smooth_sweeps, core::Range::at_least(0), "",
          "vertex-relocation sweeps over the worst elements after the collapse loop (0: off)");
  v.field("smooth_below_deg", p.smooth_below_deg, core::Range::closed(0, 60), "deg",
          "relocate vertices whose star has a metric angle below this (static remeshing)");
  v.field("dynamic_below_deg", p.dynamic_below_deg, core::Range::closed(0, 60), "deg",
          "relocate vertices whose star has a metric angle below this (dynamic remeshing)");
  v.field("corner_split_below_deg", p.corner_split_below_deg, core::Range::closed(0, 60), "deg",
          "split the opposite edge of a degree-2 boundary corner whose triangle has another metric angle below this (0: off)");
  v.field("collapse_below_deg", p.collapse_below_deg, core::Range::closed(0, 60), "deg",
          "after smoothing, collapse an edge of a triangle whose metric angle is still below this when that raises the angles around it (0: off)");
  v.field("collapse_sweeps", p.collapse_sweeps, core::Range::at_least(0), "",
          "sweeps of worst-element collapses (0: off)");
  v.field("smooth_backtracks", p.smooth_backtracks, core::Range::at_least(0), "",
          "halvings of a refused move toward its target before giving up");
  v.field("smooth_min_gain_deg", p.smooth_min_gain_deg, core::Range::nonnegative(), "deg",
          "smallest rise of a star's smallest metric angle a relocation needs");
  v.field("max_world_deviation", p.max_world_deviation, core::Range::nonnegative(), "",
          "largest change of the world surface a relocation may cause, in star mean edge lengths");
  v.field("max_strain_change", p.max_strain_change, core::Range::nonnegative(), "",
          "how far a relocated star's principal stretches may leave the old star's range");
  v.field("swap_sweeps", p.swap_sweeps, core::Range::at_least(0), "",
          "final quality edge-swap sweeps (0: off)");
  v.field("swap_min_gain_deg", p.swap_min_gain_deg, core::Range::positive(), "deg",
          "smallest rise of a quad's smallest metric angle that a quality swap needs");
}

template <class V>
void visit(V& v, RemeshParams& p) {
  v.field("enabled", p.enabled, "remesh every frame");
  v.field("uniform_once", p.uniform_once, "refine once to an isotropic size_min mesh, then keep it fixed");
  v.object("sizing", p.sizing, "the sizing field");
  v.field("edge_flip_threshold", p.edge_flip_threshold, core::Range::nonnegative(), "", "ε, flip hysteresis");
  v.field("collapse_hysteresis", p.collapse_hysteresis, core::Range::closed(0, 0.5), "", "α, collapse hysteresis");
  v.field("flip_max_world_deviation", p.flip_max_world_deviation, core::Range::nonnegative(), "",
          "refuse a flip that moves the world surface by more than this fraction of the quad's mean world side");
  v.field("collapse_max_world_deviation", p.collapse_max_world_deviation, core::Range::nonnegative(), "",
          "refuse a collapse that moves the world surface by more than this fraction of the removed vertex's mean world spoke");
  v.field("flip_round_factor", p.flip_round_factor, core::Range::positive(), "", "flip rounds cap / #vertices");
  v.field("split_rounds_max", p.split_rounds_max, core::Range::at_least(1), "", "split passes cap");
  v.field("split_redirect_size", p.split_redirect_size, core::Range::at_least(1), "",
          "split a valid edge of an invalid edge's triangle first when its size in the metric of the triangle's other two edges exceeds this");
  v.field("collapse_rounds_max", p.collapse_rounds_max, core::Range::at_least(1), "", "collapse passes cap");
  v.field("max_faces", p.max_faces, core::Range::at_least(1), "",
          "most triangles remeshing (or the cloth's generated sheet) may create; refused up front from the estimate");
  v.field("conserve_momentum", p.conserve_momentum, "momentum-conserving velocity correction on collapse");
  v.object("improve", p.improve, "quality passes after the collapse loop: smoothing and quality swaps");
}

}  // namespace loom::remesh
