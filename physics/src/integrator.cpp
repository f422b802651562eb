// Backward Euler, one linearised Newton step (METHOD.md §4).
#include "loom/physics/integrator.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/physics/cholmod_solver.hpp"
#include "loom/physics/sparse_product.hpp"
#include "loom/physics/multigrid.hpp"
#include "loom/physics/nested_dissection.hpp"
#include "loom/physics/strain_limiting.hpp"

namespace loom::physics {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
// Rows of the step's matrix per vertex (its three coordinates): the groups of the vertex ordering.
constexpr int kRowsPerVertex = 3;
std::string at_step(long step) { return "step " + std::to_string(step) + ": "; }

void check_finite_state(const State& s, long step) {
  for (int i = 0; i < s.num_vertices(); ++i) {
    if (!s.x.row(i).allFinite())
      throw SolverError(at_step(step) + "NaN/inf in the state: position of vertex " + std::to_string(i));
    if (!s.v.row(i).allFinite())
      throw SolverError(at_step(step) + "NaN/inf in the state: velocity of vertex " + std::to_string(i));
  }
}
}  // namespace

Integrator::Integrator(IntegratorParams params, ConstraintSolverParams solver)
    : params_(params), solver_(solver) {}
Integrator::~Integrator() = default;

StepReport Integrator::step(State& state, const StepInputs& in) {
  StepReport rep;
  const long step = in.step_index;
  const double dt = in.dt;
  if (!(dt > 0)) throw SolverError(at_step(step) + "time step must be positive");
  check_finite_state(state, step);
  const int n = state.num_vertices();

  // ---- assembly: A = M + dt(dt+γ) H_el + dt² H_handle,  b = dt (f - (dt+γ) H_el v - dt H_handle v)
  auto t0 = Clock::now();
  const double gamma = state.material.damping;
  AssemblyOptions opt;
  opt.mass_scale = 1.0;
  opt.elastic_scale = dt * (dt + gamma);
  opt.handle_scale = dt * dt;
  opt.elastic_hv_scale = dt + gamma;
  opt.handle_hv_scale = dt;
  // repulsion penalties enter like handle springs (γ = 0); friction as implicit damping:
  // (M + dt C) Δv = dt (-C v + ...)   (METHOD.md §5)
  opt.repulsion_scale = dt * dt;
  opt.repulsion_hv_scale = dt;
  opt.friction_scale = dt;
  opt.friction_dt = dt;
  opt.contact_predictor_dt = dt;  // contact linearised at x + dt v (assembly.hpp)
  rep.pattern_rebuilt = !matrix_.matches(state);
  AssemblyResult res;
  try {
    assemble(state, in.forces, opt, &matrix_, res);
  } catch (const SolverError& e) {
    throw SolverError(at_step(step) + e.what());
  }
  rep.elastic_energy = res.elastic_energy();
  rep.active_repulsion_pairs = res.active_repulsion_pairs;
  Eigen::VectorXd rhs = dt * (res.force - res.hv);  // METHOD.md §4, dt (f + (dt + γ) K v)

  // ---- hard pins: prescribed Δv, eliminated from the system
  Eigen::VectorXd dv_fixed = Eigen::VectorXd::Zero(3 * n);
  std::vector<std::uint8_t> fixed(n, 0);
  for (int i = 0; i < n; ++i)
    if (state.pinned[i]) {
      fixed[i] = 1;
      dv_fixed.segment<3>(3 * i) = -state.v.row(i).transpose();  // stays put: v = 0
    }
  for (std::size_t k = 0; k < in.pin_vertices.size(); ++k) {
    const int i = in.pin_vertices[k];
    if (i < 0 || i >= n || !state.pinned[i])
      throw SolverError(at_step(step) + "pin target given for vertex " + std::to_string(i) +
                        ", which is not a pinned vertex");
    const Eigen::Vector3d v_new = (in.pin_targets.row(k) - state.x.row(i)).transpose() / dt;
    dv_fixed.segment<3>(3 * i) = v_new - state.v.row(i).transpose();
  }
  {
    const Eigen::SparseMatrix<double>& A = matrix_.matrix();
    for (int i = 0; i < n; ++i) {
      if (!fixed[i]) continue;
      for (int c = 0; c < 3; ++c) {
        const int col = 3 * i + c;
        for (Eigen::SparseMatrix<double>::InnerIterator it(A, col); it; ++it)
          rhs[it.row()] -= it.value() * dv_fixed[col];
      }
    }
    for (int i = 0; i < n; ++i)
      if (fixed[i]) {
        matrix_.fix_vertex(i);
        rhs.segment<3>(3 * i) = dv_fixed.segment<3>(3 * i);
      }
  }
  rep.seconds_assembly = seconds_since(t0);

  // ---- linear solve
  t0 = Clock::now();
  Eigen::VectorXd dv;
  if (params_.linear_solver == LinearSolver::Cholmod)
    solve_cholmod(in, rhs, dv, rep);
  else if (params_.linear_solver == LinearSolver::Cholesky)
    solve_direct(state, in, rhs, dv, rep);
  else
    solve_cg(state, in, rhs, dv, rep);
  for (int i = 0; i < n; ++i)
    if (!dv.segment<3>(3 * i).allFinite())
      throw SolverError(at_step(step) + "the linear solve produced NaN/inf at vertex " + std::to_string(i));
  iterate_contact(state, in, opt, rhs, fixed, dv, rep);
  rep.seconds_solve = seconds_since(t0);

  // ---- update (on a copy: the state stays untouched if anything below fails)
  State next = state;
  for (int i = 0; i < n; ++i) next.v.row(i) += dv.segment<3>(3 * i).transpose();
  next.x0 = state.x;
  next.x = state.x + dt * next.v;
  for (std::size_t k = 0; k < in.pin_vertices.size(); ++k)  // exact landing on pin targets
    next.x.row(in.pin_vertices[k]) = in.pin_targets.row(k);

  t0 = Clock::now();
  rep.strain_limits = limit_strain(next, dt, solver_);
  rep.seconds_strain_limits = seconds_since(t0);
  if (!rep.strain_limits.converged) {
    const int face = rep.strain_limits.worst_constraint / 4;
    throw SolverError(at_step(step) + "strain limiting did not converge after " +
                      std::to_string(rep.strain_limits.outer_iterations) +
                      " multiplier updates: violation " + num(rep.strain_limits.violation) +
                      " at face " + std::to_string(face));
  }
  check_finite_state(next, step);
  state = std::move(next);
  return rep;
}

void Integrator::solve_direct(const State& state, const StepInputs& in, const Eigen::VectorXd& rhs,
                              Eigen::VectorXd& dv, StepReport& rep) {
  const Eigen::SparseMatrix<double>& A = matrix_.matrix();
  const bool nd = params_.ordering == FillOrdering::NestedDissection;
  // the nested-dissection order comes from u, so it is redone after every rebuild of the state
  if (analysed_builds_ != matrix_.pattern_builds() || (nd && nd_rebuild_ != state.rebuild_version)) {
    if (nd) {
      // P A Pᵀ has a fixed pattern too: record which slot of A each of its values comes from
      const std::vector<int> order = nested_dissection_order(state, params_.dissection_leaf_size);
      nd_perm_.resize(A.rows());
      for (std::size_t k = 0; k < order.size(); ++k)
        for (int c = 0; c < 3; ++c) nd_perm_.indices()[3 * order[k] + c] = static_cast<int>(3 * k + c);
      Eigen::SparseMatrix<double> slots = A;
      for (Eigen::Index k = 0; k < slots.nonZeros(); ++k) slots.valuePtr()[k] = static_cast<double>(k);
      nd_matrix_ = slots.twistedBy(nd_perm_);
      nd_matrix_.makeCompressed();
      nd_source_slot_.resize(nd_matrix_.nonZeros());
      for (Eigen::Index k = 0; k < nd_matrix_.nonZeros(); ++k)
        nd_source_slot_[k] = static_cast<int>(nd_matrix_.valuePtr()[k]);
      ldlt_nd_.analyzePattern(nd_matrix_);
      nd_rebuild_ = state.rebuild_version;
    } else {
      ldlt_.analyzePattern(A);
    }
    analysed_builds_ = matrix_.pattern_builds();
  }
  Eigen::VectorXd D;
  bool ok = false;
  if (nd) {
    for (std::size_t k = 0; k < nd_source_slot_.size(); ++k) nd_matrix_.valuePtr()[k] = A.valuePtr()[nd_source_slot_[k]];
    ldlt_nd_.factorize(nd_matrix_);
    ok = ldlt_nd_.info() == Eigen::Success;
    D = ldlt_nd_.vectorD();
  } else {
    ldlt_.factorize(A);
    ok = ldlt_.info() == Eigen::Success;
    D = ldlt_.vectorD();
  }
  // A singular or indefinite system: a (near-)zero or negative pivot; name its vertex.
  Eigen::Index worst = 0;
  const double dmax = D.cwiseAbs().maxCoeff();
  D.minCoeff(&worst);
  if (!ok || !(D[worst] > params_.singular_pivot_ratio * dmax)) {
    int dof = 0;
    if (nd) {
      const auto& pinv = ldlt_nd_.permutationPinv().indices();  // empty for the natural order
      const int permuted = pinv.size() > 0 ? pinv[worst] : static_cast<int>(worst);
      for (int k = 0; k < nd_perm_.size(); ++k)
        if (nd_perm_.indices()[k] == permuted) dof = k;
    } else {
      dof = ldlt_.permutationPinv().indices()[worst];
    }
    throw SolverError(at_step(in.step_index) + "singular system matrix: pivot " + num(D[worst]) +
                      " (largest " + num(dmax) + ") at vertex " + std::to_string(dof / 3) +
                      " coordinate " + std::to_string(dof % 3) +
                      " (zero mass and no stiffness, or a NaN in the matrix)");
  }
  if (nd)
    dv = nd_perm_.transpose() * ldlt_nd_.solve(nd_perm_ * rhs);
  else
    dv = ldlt_.solve(rhs);
  rep.linear_residual = rhs.norm() > 0 ? (A * dv - rhs).norm() / rhs.norm() : 0.0;
}

void Integrator::prepare_cholmod(const StepInputs& in) {
  const Eigen::SparseMatrix<double>& A = matrix_.matrix();
  const bool tree = params_.cholmod_numeric == CholmodNumeric::Tree;
  SupernodalOptions options;
  options.min_task_flops = params_.tree_task_flops;
  options.heavy_supernode_flops = params_.tree_heavy_supernode_flops;
  if (!cholmod_ || cholmod_->openmp() != params_.cholmod_openmp || cholmod_->tree() != tree ||
      cholmod_->tree_options().min_task_flops != options.min_task_flops ||
      cholmod_->tree_options().heavy_supernode_flops != options.heavy_supernode_flops)
    cholmod_ = std::make_unique<CholmodSolver>(params_.cholmod_openmp, tree, options);
  if (analysed_builds_ == matrix_.pattern_builds() && cholmod_->analyzed()) return;  // once per pattern
  try {
    analysed_builds_ = -1;
    cholmod_->analyze(A, params_.cholmod_vertex_ordering ? kRowsPerVertex : 1);
    analysed_builds_ = matrix_.pattern_builds();
  } catch (const SolverError& e) {
    const std::string what = e.what();
    throw SolverError(what.rfind("step ", 0) == 0 ? what : at_step(in.step_index) + what);
  }
}

void Integrator::solve_cholmod(const StepInputs& in, const Eigen::VectorXd& rhs, Eigen::VectorXd& dv, StepReport& rep) {
  Eigen::SparseMatrix<double>& A = matrix_.matrix();
  if (!A.isCompressed()) A.makeCompressed();
  prepare_cholmod(in);
  try {
    const long bad = cholmod_->factorize(A);
    if (bad >= 0)
      throw SolverError(at_step(in.step_index) + "singular system matrix: not positive definite at vertex " +
                        std::to_string(bad / 3) + " coordinate " + std::to_string(bad % 3) +
                        " (zero mass and no stiffness, or a NaN in the matrix)");
    dv = cholmod_->solve(rhs);
  } catch (const SolverError& e) {
    const std::string what = e.what();
    throw SolverError(what.rfind("step ", 0) == 0 ? what : at_step(in.step_index) + what);
  }
  rep.linear_residual = rhs.norm() > 0 ? (symmetric_times(A, dv) - rhs).norm() / rhs.norm() : 0.0;
}

Eigen::VectorXd Integrator::solve_again(const State& state, const StepInputs& in, const Eigen::VectorXd& rhs) {
  if (params_.linear_solver == LinearSolver::Cholmod) return cholmod_->solve(rhs);
  if (params_.linear_solver == LinearSolver::Cholesky) {
    if (params_.ordering == FillOrdering::NestedDissection) return nd_perm_.transpose() * ldlt_nd_.solve(nd_perm_ * rhs);
    return ldlt_.solve(rhs);
  }
  // CG: a cold start (the previous step's Δv is no guess for a correction), warm start kept
  Eigen::VectorXd keep = last_dv_, x;
  last_dv_.resize(0);
  StepReport scratch;
  solve_cg(state, in, rhs, x, scratch);
  last_dv_ = keep;
  return x;
}

void Integrator::solve_cg(const State& state, const StepInputs& in, const Eigen::VectorXd& rhs,
                          Eigen::VectorXd& dv, StepReport& rep) {
  const Eigen::SparseMatrix<double>& A = matrix_.matrix();
  for (int k = 0; k < A.rows(); ++k)
    if (!(A.coeff(k, k) > 0))
      throw SolverError(at_step(in.step_index) + "singular system matrix: diagonal " +
                        num(A.coeff(k, k)) + " at vertex " + std::to_string(k / 3) +
                        " coordinate " + std::to_string(k % 3));
  const bool warm = params_.cg_warm_start && last_dv_.size() == rhs.size();
  auto run = [&](auto& cg) {
    cg.setTolerance(params_.cg_tolerance);
    cg.setMaxIterations(params_.cg_max_iterations);
    cg.compute(A);
    dv = warm ? Eigen::VectorXd(cg.solveWithGuess(rhs, last_dv_)) : Eigen::VectorXd(cg.solve(rhs));
    rep.linear_iterations = static_cast<int>(cg.iterations());
    rep.linear_residual = cg.error();
    return cg.info();
  };
  Eigen::ComputationInfo info;
  if (params_.cg_preconditioner == CgPreconditioner::Multigrid) {
    // aggregation and prolongators once per sparsity pattern, coarse operators every step
    try {
      if (!multigrid_ || multigrid_builds_ != matrix_.pattern_builds() || multigrid_rebuild_ != state.rebuild_version) {
        multigrid_ = std::make_unique<Multigrid>(params_.multigrid);
        multigrid_->setup(A, state.x);
        multigrid_builds_ = matrix_.pattern_builds();
        multigrid_rebuild_ = state.rebuild_version;
      } else {
        multigrid_->update(A);
      }
    } catch (const SolverError& e) {
      throw SolverError(at_step(in.step_index) + e.what());
    }
    if (warm) dv = last_dv_;
    else dv.setZero(rhs.size());
    const PcgResult r = pcg_solve(A, rhs, dv, *multigrid_, params_.cg_tolerance, params_.cg_max_iterations);
    rep.linear_iterations = r.iterations;
    rep.linear_residual = r.relative_residual;
    info = r.converged ? Eigen::Success : Eigen::NoConvergence;
  } else if (params_.cg_preconditioner == CgPreconditioner::IncompleteCholesky) {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                             Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>>
        cg;
    info = run(cg);
  } else {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                             Eigen::DiagonalPreconditioner<double>>
        cg;
    info = run(cg);
  }
  if (info == Eigen::Success) last_dv_ = dv;
  else last_dv_.resize(0);
  if (info != Eigen::Success)
    throw SolverError(at_step(in.step_index) + "CG did not converge: relative residual " +
                      num(rep.linear_residual) + " after " + std::to_string(rep.linear_iterations) +
                      " iterations");
}

}  // namespace loom::physics
