#pragma once
// One assembly routine for every energy of METHOD.md §4: stretching (per face), bending (per
// hinge), gravity, wind (per face, explicit), handle springs (per handle vertex) and the
// proximity repulsion penalties and implicit friction of METHOD.md §5 (per pair). It sums
// energies, forces and, when a matrix is given, the scaled element Hessians into the fixed
// sparsity pattern, plus the product of those Hessians with a velocity (for damping terms).
#include <Eigen/Core>
#include <vector>

#include "loom/physics/energies/external.hpp"
#include "loom/physics/response/repulsion.hpp"
#include "loom/physics/state.hpp"
#include "loom/physics/system_matrix.hpp"

namespace loom::physics {

// What acts on the cloth during one step besides its own elasticity.
struct ExternalForces {
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s^2
  Wind wind;
  // Soft handles: k handle vertices pulled towards k x 3 targets (m) with `handle_stiffness`.
  std::vector<int> handle_vertices;
  MatX3 handle_targets;
  double handle_stiffness = 0.0;  // N/m
  // Optional strength w in [0, 1] per handle vertex (a handle fading out): stiffness w k.
  // Empty: 1 for every handle vertex.
  std::vector<double> handle_weights;
  // Proximity pairs of this step (METHOD.md §5) with the penalty stiffness k (N/m) and the
  // repulsion thickness (m): the penalty acts within d = 2 x repulsion_thickness.
  std::vector<response::RepulsionPair> repulsion_pairs;
  double repulsion_stiffness = 0.0;      // N/m
  double repulsion_thickness = 0.0;      // m
  double friction_min_slip_speed = 0.0;  // m/s, floor of |v_t| in the friction coefficient
  // The distance d within which the penalties act (m).
  double penalty_range() const { return 2.0 * repulsion_thickness; }
};

// Which terms are summed (tests switch them one by one).
struct EnergyTerms {
  bool stretching = true, bending = true, gravity = true, wind = true, handles = true;
  bool repulsion = true, friction = true;
};

struct AssemblyOptions {
  EnergyTerms terms;
  bool project_psd = true;        // eigen-clamp each element Hessian
  // Matrix += mass_scale M + elastic_scale Σ H_elastic + handle_scale Σ H_handle
  double mass_scale = 0.0;
  double elastic_scale = 1.0;
  double handle_scale = 1.0;
  // hv += elastic_hv_scale Σ H_elastic v + handle_hv_scale Σ H_handle v   (v = state.v)
  double elastic_hv_scale = 0.0;
  double handle_hv_scale = 0.0;
  // Matrix += repulsion_scale Σ H_repulsion + friction_scale Σ C_friction;
  // hv += repulsion_hv_scale Σ H_repulsion v. Friction (force -C v) needs the step's dt for its
  // cap c <= m_eff/dt and is skipped while friction_dt is 0.
  double repulsion_scale = 1.0;
  double friction_scale = 0.0;
  double repulsion_hv_scale = 0.0;
  double friction_dt = 0.0;  // s
  // The contact terms (repulsion and friction's normal force) are evaluated at the cloth
  // positions x + contact_predictor_dt v (the inertial predictor of the step; 0: at x) with the
  // obstacles at the end of the step, and linearised there: their Hessian-velocity products are
  // then not added (the predictor already carries the motion v dt). A penalty linearised at the
  // start of the step, where the cloth has not yet moved with the obstacle pushing it, sees a
  // deep violation: a tangent far too stiff, a force far too large for friction.
  double contact_predictor_dt = 0.0;  // s
};

struct AssemblyResult {
  double stretching_energy = 0, bending_energy = 0, gravity_energy = 0, handle_energy = 0;
  double repulsion_energy = 0;
  int active_repulsion_pairs = 0;  // pairs with a positive violation
  // 3n (N): -∇(W_stretch + W_bend + W_gravity + W_handles + W_repulsion) + wind - C v (friction)
  Eigen::VectorXd force;
  Eigen::VectorXd hv;     // 3n: the scaled Hessian-velocity products (zero unless requested)
  double elastic_energy() const { return stretching_energy + bending_energy; }
  double potential_energy() const {
    return stretching_energy + bending_energy + gravity_energy + handle_energy + repulsion_energy;
  }
};

// Bending stiffness k_b of every hinge (N m, h entries). Analytic material: `bending` everywhere.
// Data-driven material (ARCSIM_FORMAT.md §8.4): k_e from the curvature κ = θ l / (A0 + A1) at the
// state's positions x and the edge's material direction; assemble evaluates it at the positions
// it assembles, which for the implicit step are the start-of-step positions, and holds it constant
// when differentiating (k_e frozen per step, as in the reference). θ here is ARCSim's signed angle
// (§7.4), the negative of bending::dihedral_angle: positive when the cloth folds towards the front
// side of its faces (the side their counter-clockwise normals point to).
Eigen::VectorXd hinge_bending_stiffness(const State& state);

// Sums every enabled term at the state's positions. `matrix` (optional) must match the state's
// topology; its values are overwritten. Throws SolverError naming the face, hinge or vertex
// whose energy or force is not finite.
void assemble(const State& state, const ExternalForces& ext, const AssemblyOptions& opt,
              SystemMatrix* matrix, AssemblyResult& out);

}  // namespace loom::physics
