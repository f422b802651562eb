#pragma once
// Backward Euler with one linearised Newton step per time step (METHOD.md §4, Baraff & Witkin):
//   (M - dt(dt + γ) K) Δv = dt (f + (dt + γ) K v),   v += Δv,  x += dt v,
// K = ∂f/∂x = -H with every element Hessian H projected PSD; γ (material damping) applies to
// the elastic terms, handle springs enter with γ = 0. Hard pins are prescribed DOFs: their Δv
// is fixed so that they land on their targets, and their rows/columns are eliminated.
// Proximity repulsion (StepInputs::forces.repulsion_pairs) enters like the handle springs
// (scale dt², γ = 0) and friction as implicit damping (+ dt C in the matrix, METHOD.md §5).
// The contact terms are then iterated to their nonlinear solution (contact_iterations). Then
// strain limiting (METHOD.md §4 step 4) when the material has limits.
// The sparsity pattern and the symbolic factorisation are kept across steps and rebuilt only
// when the state's topology_version changes.
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cstdint>
#include <memory>
#include <vector>

#include "loom/physics/assembly.hpp"
#include "loom/physics/constraint_solver.hpp"
#include "loom/physics/params.hpp"
#include "loom/physics/state.hpp"
#include "loom/physics/system_matrix.hpp"

namespace loom::physics {

class CholmodSolver;
class Multigrid;

struct StepInputs {
  double dt = 0.005;        // s
  long step_index = 0;      // for error messages
  ExternalForces forces;    // gravity, wind, soft handles with targets at t + dt
  // Hard pins (state.pinned): prescribed positions at t + dt, k x 3 for `pin_vertices`;
  // pinned vertices not listed stay where they are (v = 0).
  std::vector<int> pin_vertices;
  MatX3 pin_targets;
};

struct StepReport {
  int linear_iterations = 0;   // CG iterations (0 for the direct solve)
  double linear_residual = 0;  // relative residual of the linear solve
  bool pattern_rebuilt = false;
  ConstraintReport strain_limits;
  double elastic_energy = 0;   // at the start of the step (J)
  int active_repulsion_pairs = 0;  // proximity pairs with a positive penalty at the step start
  int contact_iterations = 0;      // chord iterations on the contact terms (IntegratorParams)
  double contact_correction = 0;   // the last iteration's largest velocity correction (m/s)
  // wall-clock seconds per phase
  double seconds_assembly = 0, seconds_solve = 0, seconds_strain_limits = 0;
};

class Integrator {
 public:
  explicit Integrator(IntegratorParams params = {}, ConstraintSolverParams solver = {});
  ~Integrator();
  // Advances the state by one step. On failure throws SolverError ("step N: ...", naming the
  // vertex, face or hinge) and leaves the state as it was before the step.
  StepReport step(State& state, const StepInputs& in);
  const SystemMatrix& system() const { return matrix_; }
  // The previous step's Δv, the warm start of the iterative solver (empty when there is none):
  // the only result of one step that the next one reads, saved in run checkpoints.
  const Eigen::VectorXd& warm_start() const { return last_dv_; }
  void set_warm_start(const Eigen::VectorXd& dv) { last_dv_ = dv; }

 private:
  void solve_direct(const State& state, const StepInputs& in, const Eigen::VectorXd& rhs,
                    Eigen::VectorXd& dv, StepReport& rep);
  void solve_cholmod(const StepInputs& in, const Eigen::VectorXd& rhs, Eigen::VectorXd& dv, StepReport& rep);
  // linear_solver cholmod: the solver for the current parameters and, once per pattern, its
  // symbolic analysis.
  void prepare_cholmod(const StepInputs& in);
  // Solves the step's system again for another right-hand side, reusing its factorisation.
  Eigen::VectorXd solve_again(const State& state, const StepInputs& in, const Eigen::VectorXd& rhs);
  // The contact iterations (IntegratorParams::contact_iterations) on dv; `opt` are the step's
  // assembly options, `rhs` its right-hand side, `fixed` its prescribed vertices.
  void iterate_contact(const State& state, const StepInputs& in, const AssemblyOptions& opt, const Eigen::VectorXd& rhs,
                       const std::vector<std::uint8_t>& fixed, Eigen::VectorXd& dv, StepReport& rep);
  void solve_cg(const State& state, const StepInputs& in, const Eigen::VectorXd& rhs, Eigen::VectorXd& dv,
                StepReport& rep);

  IntegratorParams params_;
  ConstraintSolverParams solver_;
  SystemMatrix matrix_;
  SystemMatrix contact_matrix_;  // the contact terms alone (contact iterations)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;  // AMD ordering
  // nested dissection: the permuted matrix P A Pᵀ, factored in natural order
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt_nd_;
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> nd_perm_;  // original dof -> permuted
  Eigen::SparseMatrix<double> nd_matrix_;
  std::vector<int> nd_source_slot_;  // value slot of A that each value of P A Pᵀ copies
  long analysed_builds_ = -1;  // matrix_.pattern_builds() at the last symbolic analysis
  long nd_rebuild_ = -1;       // State::rebuild_version of the nested-dissection order
  std::unique_ptr<CholmodSolver> cholmod_;  // linear_solver cholmod
  Eigen::VectorXd last_dv_;    // previous step's Δv (CG warm start)
  // multigrid preconditioner: hierarchy set up at matrix_.pattern_builds() == multigrid_builds_
  // and State::rebuild_version == multigrid_rebuild_ (its near-nullspace comes from x)
  std::unique_ptr<Multigrid> multigrid_;
  long multigrid_builds_ = -1, multigrid_rebuild_ = -1;
};

}  // namespace loom::physics
