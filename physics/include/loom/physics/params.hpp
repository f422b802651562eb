#pragma once
// Physics parameters (METHOD.md §4-§7) with defaults and units. CGAL-free.
#include <memory>
#include <string>

#include "loom/core/params_io.hpp"

namespace loom::physics {

class DataMaterial;  // materials/data_material.hpp

struct StrainLimits {
  bool enabled = false;
  double min = 0.95;  // smallest principal stretch
  double max = 1.05;  // largest principal stretch
};

// Cloth material (METHOD.md §4 forces, §7 strain limits).
// Either analytic (density, k0..k3, bending) or data-driven: `data` names an ARCSim material file
// (ARCSIM_FORMAT.md §8, Wang, O'Brien and Ramamoorthi 2011) whose density and stretching and
// bending tables replace density, k0..k3 and bending, scaled by the multipliers (§2.3).
struct Material {
  double density = 0.15;  // kg/m^2 (areal)
  // Orthotropic StVK in the warp/weft frame: W = A [k0 E00² + 2 k1 E00 E11 + k2 E11² + k3 E01²] / 2
  double k0 = 5000.0;  // N/m
  double k1 = 1000.0;  // N/m
  double k2 = 5000.0;  // N/m
  double k3 = 1500.0;  // N/m
  double bending = 5e-5;  // k_b, N m
  double damping = 0.0;   // γ, s (stiffness-proportional damping)
  StrainLimits strain_limits;
  // ---- data-driven material (ARCSIM_FORMAT.md §8; materials/data_material.hpp) ----
  std::string data;              // material file, relative to the scene's folder; "" = analytic
  double thicken = 1.0;          // multiplies density, stretching and bending (§2.3)
  double density_mult = 1.0;     // multiplies the file's area density
  double stretching_mult = 1.0;  // multiplies every stretching sample (after the clamp and factor 2)
  double bending_mult = 1.0;     // multiplies the bending table
  // true: the stretching force is the exact gradient of E(G) = (A/2) Gᵀ K(G) G including dK/dG
  // (conservative); false: ARCSim's force with K frozen (dK/dG ignored, §8.3)
  bool stiffness_derivative = true;
  // The loaded table (not serialised): set by load_material_data from `data` and the multipliers.
  std::shared_ptr<const DataMaterial> data_table;
};

// The linear solve of the implicit step.
// cholmod: supernodal Cholesky (SuiteSparse CHOLMOD); cholesky: Eigen's simplicial LDLᵀ with the
// `ordering` below; cg: preconditioned conjugate gradients.
enum class LinearSolver { Cholmod, Cholesky, ConjugateGradient };
enum class CgPreconditioner { Diagonal, IncompleteCholesky, Multigrid };
// Smoothed-aggregation algebraic multigrid preconditioner of CG (physics/multigrid.hpp).
struct MultigridParams {
  int coarse_size = 500;            // dofs at or below which a level is solved directly (LDLT)
  int max_levels = 12;              // levels including the finest
  // θ: block (i,j) is strong when |A_ij| > θ sqrt(|A_ii| |A_jj|); 0.05 keeps the CG iterations of the
  // hanging-sheet benchmark flat under refinement (0 coarsens faster but iterations grow)
  double strength_threshold = 0.05;
  int smoother_sweeps = 1;          // block Gauss-Seidel sweeps before and after the coarse correction
  double prolongator_damping = 4.0 / 3.0;  // ω ρ(D⁻¹A) of the prolongator smoother P = (I - ω D⁻¹A) P_tent
  int spectral_radius_iterations = 15;     // power iterations estimating ρ(D⁻¹A)
  bool rotations = true;            // near-nullspace: 3 rigid rotations besides the 3 translations
};
enum class FillOrdering { NestedDissection, Amd };
// Who computes the numeric factor and the solves of linear_solver cholmod, on CHOLMOD's symbolic
// analysis: cholmod (its supernodal routines, on the serial BLAS, one thread) or tree
// (SupernodalCholesky: left-looking, in parallel over the supernodal elimination tree, Eigen's
// dense kernels; the same factor for any thread count, not bit-identical to CHOLMOD's).
enum class CholmodNumeric { Cholmod, Tree };
struct IntegratorParams {
  LinearSolver linear_solver = LinearSolver::Cholmod;
  FillOrdering ordering = FillOrdering::NestedDissection;  // of the Cholesky factorisation
  int dissection_leaf_size = 64;   // vertices per nested-dissection leaf
  // CHOLMOD's own OpenMP loops (inside its supernodal factorisation): false runs them on the
  // calling thread. CHOLMOD opens a parallel region of 4 threads per large supernode; on the
  // 2-core machine the thread hand-offs cost more than they save (sheet_on_sphere, 40 frames:
  // linear solve 13.5 s with them, 7.2 s without; the uniform 16,641-vertex sheet 14.5 s and
  // 8.1 s over 4 frames). The factors are the same either way.
  bool cholmod_openmp = false;
  // CHOLMOD's nested-dissection ordering computed on the vertex graph (each vertex's three rows
  // kept together) instead of the 3n x 3n scalar graph. The analysis runs after every remesh and
  // takes a sixth of the time (grid of 2,209 vertices: 58 -> 10 ms; 32,400 vertices: 1.24 ->
  // 0.26 s), for 1-4% more factor entries and 3-13% more flops. Off by default: at the shipped
  // scenes' sizes the whole run is no faster (sheet_on_sphere, per vertex), and it changes the
  // rounding and so the trajectory; on for meshes of tens of thousands of vertices
  // (docs/SCENES.md, Performance).
  bool cholmod_vertex_ordering = false;
  // tree by default: on the implicit step's matrices a factorisation and a solve take 0.33-0.52x
  // CHOLMOD's time on 2 cores (6,912 to 98,283 rows; bench/physics_factorise_bench.cpp, table in
  // docs/SCENES.md, Performance).
  CholmodNumeric cholmod_numeric = CholmodNumeric::Tree;
  // cholmod_numeric tree, how its work is cut into tasks (the factor does not depend on either):
  // subtrees of the supernodal tree with fewer flops than tree_task_flops run as one task (a task
  // costs about a microsecond to schedule; 2e5 flops take tens of them), and a supernode of at
  // least tree_heavy_supernode_flops cuts its columns into chunks that run in parallel (the top
  // separators, where the tree has no parallelism left).
  double tree_task_flops = 2e5;
  double tree_heavy_supernode_flops = 4e6;
  double cg_tolerance = 1e-8;      // relative residual
  int cg_max_iterations = 1000;
  CgPreconditioner cg_preconditioner = CgPreconditioner::IncompleteCholesky;
  bool cg_warm_start = true;       // start CG from the previous step's Δv
  MultigridParams multigrid;       // used when cg_preconditioner is Multigrid
  double handle_stiffness = 1e4;   // N/m, springs to scripted targets
  // Contact iterations: after the linearised step, chord (simplified Newton) iterations that
  // evaluate the repulsion penalties and friction exactly at the iterate and correct Δv with the
  // step's factorisation, until the correction is below contact_tolerance (m/s). The penalty
  // is cubic, so its tangent at the start of the step under-predicts the push needed against an
  // obstacle moving about the repulsion distance per step: without them the cloth falls behind
  // into the obstacle and is caught by impact zones step after step. 0: one linearised step.
  int contact_iterations = 4;
  double contact_tolerance = 1e-3;
  // A contact iteration whose correction moves some vertex by more than this multiple of the
  // penalty range d = 2 x repulsion_thickness ends the iterations (the chord model is out of range).
  // Known limit (issue 16 follow-up): at 10 a correction that moved one vertex 2.9 cm (d = 1 cm)
  // was accepted because the largest residual fell (a pair inactive at the predictor has no
  // stiffness in the chord matrix, so the correction overshoots out of the penalty's range),
  // flinging the vertex ahead of a pushing sphere (max stretch 1.9; sphere_sweep with the
  // quality passes on reaches 3.8 at frame 60). 2 removes those, but on ARCSim's square.json
  // (d = 2 mm) it raises the max stretch from 1.26 to 1.70: a bound in units of d is too tight
  // for thin repulsion layers, so the default stays 10 until the bound follows the mesh scale.
  double contact_trust_region = 10;
  // The system is singular when its smallest LDLT pivot is below this fraction of the largest.
  double singular_pivot_ratio = 1e-14;
};

// The augmented-Lagrangian solver (METHOD.md §6).
struct ConstraintSolverParams {
  double mu = 1e3;                 // penalty weight
  int outer_iterations = 20;       // multiplier updates
  int inner_iterations = 100;      // minimiser iterations per update
  double tolerance = 1e-6;         // constraint violation accepted (units of g)
  double gradient_tolerance = 1e-10;  // inner minimiser stop
  int lbfgs_memory = 10;           // L-BFGS correction pairs
  double armijo = 1e-4;            // sufficient-decrease constant of the backtracking line search
  int line_search_steps = 40;      // step halvings before the line search gives up
};

// Collisions (METHOD.md §5).
struct CollisionParams {
  bool enabled = true;
  bool self_collisions = true;
  double repulsion_thickness = 0.005;   // m
  double projection_thickness = 0.0005; // m (δ)
  double repulsion_stiffness = 1e3;     // k of the cubic penalty, N/m
  double friction_cloth = 0.6;
  double friction_obstacle = 0.3;
  double friction_min_slip_speed = 1e-3;  // m/s, floor of |v_t| in c = μ f_n / |v_t|
  bool self_pairs_interior_only = true;  // self proximity: keep pairs with interior closest points only
  // Self proximity: an edge-edge pair is dropped when its contact normal is within asin of this
  // of the tangent planes of all faces at both edges and faces at the two edges are alike
  // oriented (within acos of this; collision/proximity.hpp). Contacts between layers, folds and
  // edge-on contacts are kept; nearly parallel neighbouring edges of one bent sheet, which come
  // within the proximity distance once its edges are shorter than 2 x repulsion_thickness, are
  // joined in the tangent plane and are dropped. Without it a sheet
  // remeshed at 9 mm under gravity on a sphere gains 2.7 J of elastic energy in 5 frames from
  // those pairs (0.006 J without them). 0.5: layers meeting at 60 degrees or more; 0 keeps all.
  double self_edge_pair_normal_cosine = 0.5;
  int impact_zone_rounds = 100;
  // Consecutive rounds in which some zone's solve leaves a constraint violated by more than δ
  // (its primitives still cross: the zone's constraints are infeasible, e.g. after an unstable
  // step) before the detect/solve loop gives up as not converged, so that the step is retried
  // with a halved dt at once instead of after impact_zone_rounds.
  int impact_zone_failed_rounds = 3;
  int separation_rounds = 10;           // detect/solve rounds of separation after remeshing
  // When the separation after a remesh does not converge: true keeps the frame's pre-remesh mesh
  // (which the time step left free of intersections) and counts a rollback in telemetry; false
  // ends the run with an error.
  bool separation_rollback = true;
  int dt_halvings = 3;                  // retries with a halved time step before failing
};

template <class V>
void visit(V& v, StrainLimits& s) {
  v.field("enabled", s.enabled, "limit principal stretches");
  v.field("min", s.min, core::Range::open_closed(0, 1), "", "σ_min");
  v.field("max", s.max, core::Range::at_least(1), "", "σ_max");
}

template <class V>
void visit(V& v, Material& m) {
  v.field("density", m.density, core::Range::positive(), "kg/m^2", "areal density");
  v.field("k0", m.k0, core::Range::nonnegative(), "N/m", "warp stretching");
  v.field("k1", m.k1, core::Range::any(), "N/m", "warp-weft coupling");
  v.field("k2", m.k2, core::Range::nonnegative(), "N/m", "weft stretching");
  v.field("k3", m.k3, core::Range::nonnegative(), "N/m", "shear");
  v.field("bending", m.bending, core::Range::nonnegative(), "N m", "bending stiffness k_b");
  v.field("damping", m.damping, core::Range::nonnegative(), "s", "stiffness-proportional damping γ");
  v.object("strain_limits", m.strain_limits, "strain limiting (METHOD.md §7)");
  v.field("data", m.data,
          "ARCSim material file (density, stretching and bending tables; ARCSIM_FORMAT.md §8), relative to the "
          "scene's folder; replaces density, k0..k3 and bending; \"\" = the analytic material");
  v.field("thicken", m.thicken, core::Range::positive(), "",
          "multiplies the data material's density, stretching and bending (data only)");
  v.field("density_mult", m.density_mult, core::Range::positive(), "", "multiplies the data file's area density");
  v.field("stretching_mult", m.stretching_mult, core::Range::nonnegative(), "",
          "multiplies the data material's stretching samples");
  v.field("bending_mult", m.bending_mult, core::Range::nonnegative(), "", "multiplies the data material's bending table");
  v.field("stiffness_derivative", m.stiffness_derivative,
          "data material: exact stretching force including dK/dG (true, conservative) or ARCSim's force with "
          "the looked-up stiffness frozen (false)");
}

template <class V>
void visit(V& v, MultigridParams& p) {
  v.field("coarse_size", p.coarse_size, core::Range::at_least(1), "dofs",
          "a level with at most this many unknowns is solved by LDLT");
  v.field("max_levels", p.max_levels, core::Range::at_least(1), "", "multigrid levels including the finest");
  v.field("strength_threshold", p.strength_threshold, core::Range::closed(0, 1), "",
          "θ of the strong-connection test |A_ij| > θ sqrt(|A_ii| |A_jj|) (Frobenius norms of 3x3 blocks)");
  v.field("smoother_sweeps", p.smoother_sweeps, core::Range::at_least(1), "",
          "block Gauss-Seidel sweeps before (forward) and after (backward) the coarse correction");
  v.field("prolongator_damping", p.prolongator_damping, core::Range::open_closed(0, 2), "",
          "ω ρ(D⁻¹A) of the prolongator smoother (I - ω D⁻¹A)");
  v.field("spectral_radius_iterations", p.spectral_radius_iterations, core::Range::at_least(1), "",
          "power iterations estimating ρ(D⁻¹A)");
  v.field("rotations", p.rotations, "near-nullspace includes the 3 rigid rotations (else translations only)");
}

template <class V>
void visit(V& v, IntegratorParams& p) {
  v.choice("linear_solver", p.linear_solver,
           {{"cholmod", LinearSolver::Cholmod}, {"cholesky", LinearSolver::Cholesky}, {"cg", LinearSolver::ConjugateGradient}},
           "supernodal Cholesky (CHOLMOD), simplicial LDLT (Eigen) or preconditioned CG");
  v.choice("ordering", p.ordering,
           {{"nested_dissection", FillOrdering::NestedDissection}, {"amd", FillOrdering::Amd}},
           "fill-reducing ordering of the simplicial LDLT (linear_solver cholesky; CHOLMOD picks its own)");
  v.field("dissection_leaf_size", p.dissection_leaf_size, core::Range::at_least(1), "",
          "vertices per nested-dissection leaf");
  v.field("cholmod_openmp", p.cholmod_openmp,
          "let CHOLMOD's supernodal factorisation open its OpenMP parallel regions (false: serial, "
          "faster on few cores; the factors are the same)");
  v.field("cholmod_vertex_ordering", p.cholmod_vertex_ordering,
          "compute CHOLMOD's fill-reducing ordering on the vertex graph (a vertex's three rows together; "
          "a sixth of the analysis time) instead of the scalar graph");
  v.choice("cholmod_numeric", p.cholmod_numeric, {{"cholmod", CholmodNumeric::Cholmod}, {"tree", CholmodNumeric::Tree}},
           "numeric factorisation and solves on CHOLMOD's analysis: CHOLMOD's own (one thread) or Loom's, in "
           "parallel over the supernodal tree");
  v.field("tree_task_flops", p.tree_task_flops, core::Range::positive(), "flops",
          "cholmod_numeric tree: subtrees lighter than this run as one task");
  v.field("tree_heavy_supernode_flops", p.tree_heavy_supernode_flops, core::Range::positive(), "flops",
          "cholmod_numeric tree: supernodes at least this heavy split their columns into parallel chunks");
  v.field("cg_tolerance", p.cg_tolerance, core::Range::positive(), "", "CG relative residual");
  v.field("cg_max_iterations", p.cg_max_iterations, core::Range::at_least(1), "", "CG iteration cap");
  v.choice("cg_preconditioner", p.cg_preconditioner,
           {{"incomplete_cholesky", CgPreconditioner::IncompleteCholesky}, {"diagonal", CgPreconditioner::Diagonal},
            {"multigrid", CgPreconditioner::Multigrid}},
           "CG preconditioner");
  v.field("cg_warm_start", p.cg_warm_start, "start CG from the previous step's velocity change");
  v.object("multigrid", p.multigrid, "smoothed-aggregation multigrid preconditioner (cg_preconditioner multigrid)");
  v.field("handle_stiffness", p.handle_stiffness, core::Range::positive(), "N/m", "soft handle springs");
  v.field("contact_iterations", p.contact_iterations, core::Range::closed(0, 100), "",
          "chord iterations on the repulsion and friction terms after the linearised step (0: none)");
  v.field("contact_tolerance", p.contact_tolerance, core::Range::positive(), "m/s",
          "largest velocity correction at which the contact iterations stop");
  v.field("contact_trust_region", p.contact_trust_region, core::Range::positive(), "",
          "largest vertex displacement of one contact iteration, in units of the penalty range "
          "2 x repulsion_thickness; a larger correction ends the iterations with the best iterate");
  v.field("singular_pivot_ratio", p.singular_pivot_ratio, core::Range::positive(), "",
          "smallest/largest LDLT pivot below which the system is singular");
}

template <class V>
void visit(V& v, ConstraintSolverParams& p) {
  v.field("mu", p.mu, core::Range::positive(), "", "augmented-Lagrangian penalty μ");
  v.field("outer_iterations", p.outer_iterations, core::Range::at_least(1), "", "multiplier updates");
  v.field("inner_iterations", p.inner_iterations, core::Range::at_least(1), "", "inner iterations");
  v.field("tolerance", p.tolerance, core::Range::positive(), "", "accepted constraint violation");
  v.field("gradient_tolerance", p.gradient_tolerance, core::Range::positive(), "", "inner stop");
  v.field("lbfgs_memory", p.lbfgs_memory, core::Range::at_least(1), "", "L-BFGS correction pairs");
  v.field("armijo", p.armijo, core::Range::open_closed(0, 0.5), "", "line-search sufficient decrease");
  v.field("line_search_steps", p.line_search_steps, core::Range::at_least(1), "", "line-search halvings");
}

template <class V>
void visit(V& v, CollisionParams& p) {
  v.field("enabled", p.enabled, "handle collisions");
  v.field("self_collisions", p.self_collisions, "cloth-cloth collisions");
  v.field("repulsion_thickness", p.repulsion_thickness, core::Range::positive(), "m", "proximity distance / 2");
  v.field("projection_thickness", p.projection_thickness, core::Range::positive(), "m", "δ of impact zones");
  v.field("repulsion_stiffness", p.repulsion_stiffness, core::Range::positive(), "N/m", "cubic penalty k");
  v.field("friction_cloth", p.friction_cloth, core::Range::nonnegative(), "", "cloth-cloth μ");
  v.field("friction_obstacle", p.friction_obstacle, core::Range::nonnegative(), "", "cloth-obstacle μ");
  v.field("friction_min_slip_speed", p.friction_min_slip_speed, core::Range::positive(), "m/s",
          "slip speed floor of the implicit friction coefficient");
  v.field("self_pairs_interior_only", p.self_pairs_interior_only,
          "cloth self-proximity keeps only pairs whose closest points are inside both primitives "
          "(drops in-plane neighbours two rings away; out-of-plane contacts stay covered)");
  v.field("self_edge_pair_normal_cosine", p.self_edge_pair_normal_cosine, core::Range::closed(0, 1), "",
          "cloth self-proximity drops an edge-edge pair when |n . N| < this for its contact normal n and the "
          "normal N of every face at its edges, and two faces at its two edges have |N_a . N_b| >= this (in-plane "
          "neighbours of a sheet finer than the proximity distance; 0 keeps all)");
  v.field("impact_zone_rounds", p.impact_zone_rounds, core::Range::at_least(1), "", "detect/solve rounds cap");
  v.field("impact_zone_failed_rounds", p.impact_zone_failed_rounds, core::Range::at_least(1), "",
          "consecutive rounds whose zone solves leave a violation above projection_thickness before the "
          "impact zones give up (the step is then retried with a halved dt)");
  v.field("separation_rounds", p.separation_rounds, core::Range::at_least(1), "",
          "detect/solve rounds of the face-pair separation after remeshing (METHOD.md §3)");
  v.field("separation_rollback", p.separation_rollback,
          "a remesh whose separation does not converge is undone (the pre-remesh mesh is kept) instead of "
          "ending the run");
  v.field("dt_halvings", p.dt_halvings, core::Range::closed(0, 10), "", "time-step halvings on failure");
}

}  // namespace loom::physics
