#pragma once
// Smoothed-aggregation algebraic multigrid (Vaněk, Mandel & Brezina 1996) as the preconditioner
// of CG for the implicit step's SPD system A Δv = b (METHOD.md §4), whose unknowns come in
// blocks of 3 per vertex. Aggregates are groups of vertices (nodes of the block graph), built
// greedily in index order; the tentative prolongator spans the near-nullspace (3 translations,
// optionally 3 rigid rotations) on each aggregate, orthonormalised; it is smoothed by one damped
// block-Jacobi step, P = (I - ω D⁻¹A) P_tent with ω = damping / ρ(D⁻¹A). Coarse operators are
// Galerkin products Pᵀ A P; the coarsest is factored by LDLT. One application of the
// preconditioner is a V-cycle from zero with forward block Gauss-Seidel before and backward after
// the coarse correction, so it is a symmetric positive definite operator and CG stays valid.
//
// `setup` (aggregation, prolongators) is done once per sparsity pattern; `update` (Galerkin
// products, smoother blocks, coarse factorisation) once per matrix values.
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <vector>

#include "loom/physics/params.hpp"
#include "loom/physics/state.hpp"

namespace loom::physics {

using SparseMatrixD = Eigen::SparseMatrix<double>;

// Throws ConfigError naming the key ("multigrid.coarse_size", ...) of an out-of-range parameter.
void validate(const MultigridParams& p);

// Greedy aggregation of the nodes of a matrix with `block` x `block` blocks (Vaněk et al.):
// (1) in index order, a node whose strong neighbours are all free forms an aggregate with them;
// (2) each remaining node joins the first aggregate (from step 1) among its strong neighbours;
// (3) nodes still free form aggregates with their free strong neighbours (isolated ones alone).
// Block (i, j), i != j, is strong when |A_ij|_F > θ sqrt(|A_ii|_F |A_jj|_F).
// Returns the aggregate of every node; `num_aggregates` receives their count.
std::vector<int> aggregate_nodes(const SparseMatrixD& A, int block, double theta, int& num_aggregates);

// A symmetric level operator by dense blocks of its nodes: block column i holds the blocks A_ji
// of i's neighbours j (ascending, i included), so row i is read as Σ_j A_jiᵀ x_j.
struct BlockMatrix {
  int block = 3;
  std::vector<int> outer, nodes;  // node i's neighbours in nodes[outer[i] .. outer[i + 1])
  std::vector<double> values;     // block x block, column-major, per neighbour entry
  std::vector<int> slot;          // value k of the sparse matrix -> its index in `values`
  void build(const SparseMatrixD& A, int block_size);  // pattern, slots and values
  void fill(const SparseMatrixD& A);                   // values of A (pattern of the last build)
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;  // y = A x
  // one block Gauss-Seidel sweep x_i += A_ii⁻¹ (b - A x)_i, forward or backward over the nodes;
  // from_zero: x starts at zero (set here), which spares the not yet visited neighbours
  void gauss_seidel(const std::vector<double>& dinv, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    bool forward, bool from_zero = false) const;
  void invert_diagonal(std::vector<double>& out) const;  // A_ii⁻¹ per node
};

struct MultigridLevel {
  int block = 3;                   // unknowns per node
  SparseMatrixD A;                 // the level operator (unused on level 0: the caller's matrix)
  Eigen::MatrixXd nullspace;       // near-nullspace vectors, one per column
  std::vector<int> aggregates;     // node -> aggregate (coarse node)
  SparseMatrixD P_tent, P, R;      // to the next coarser level (R = Pᵀ); empty on the coarsest
  std::vector<int> dead;           // coarse dofs whose tentative column vanished (rank-deficient aggregate)
  std::vector<int> ap_outer, ap_inner;  // pattern of A P (column-major)
  std::vector<int> dead_slots;     // value slots of the dead dofs' diagonal in the next level's A
  std::vector<int> mirror_to, mirror_from;  // next level's A: lower-triangle slot <- its upper twin
  BlockMatrix blocks;              // the level operator by blocks (all levels but the coarsest)
  std::vector<double> diag_inverse;  // block x block inverse of each diagonal block (column-major)
  double spectral_radius = 0;      // estimated ρ(D⁻¹A)
  Eigen::VectorXd x, b, r;         // V-cycle work vectors
};

class Multigrid {
 public:
  explicit Multigrid(MultigridParams params = {});

  // Builds the hierarchy for A (SPD, 3x3 blocks per vertex) and vertex positions (n x 3, for
  // the rotations of the near-nullspace) and computes its operators for A's current values.
  // A must stay alive and keep its pattern until the next setup: apply() reads it.
  void setup(const SparseMatrixD& A, const MatX3& positions);
  // New values of A with the pattern of the last setup: Galerkin operators, smoother blocks and
  // coarse factorisation. Throws SolverError when the coarse factorisation fails.
  void update(const SparseMatrixD& A);
  // z = M⁻¹ r: one V-cycle from a zero initial guess.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z);

  bool ready() const { return fine_ != nullptr; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  const MultigridLevel& level(int l) const { return levels_[l]; }
  const SparseMatrixD& level_matrix(int l) const { return l == 0 ? *fine_ : levels_[l].A; }
  // Σ nnz(A_l) / nnz(A_0).
  double operator_complexity() const;

 private:
  // A_{l+1} = R_l A_l P_l, identity on the dead coarse dofs: patterns (setup), values (update)
  void galerkin_symbolic(int l);
  void galerkin_numeric(int l);
  void build_smoother(int l);           // A_l by blocks and the inverses of its diagonal blocks
  void finish();                        // smoothers of all levels, coarsest factorisation
  void vcycle(int l);

  MultigridParams params_;
  const SparseMatrixD* fine_ = nullptr;
  std::vector<MultigridLevel> levels_;
  Eigen::SimplicialLDLT<SparseMatrixD> coarse_solver_;
  bool analysed_ = false;  // coarse_solver_ has the coarsest pattern of the last setup
};

struct PcgResult {
  int iterations = 0;
  double relative_residual = 0;  // |b - A x| / |b|
  bool converged = false;
};
// Preconditioned CG on A x = b from the guess in x (zero it for a cold start), stopping when
// |b - A x| <= tolerance |b| (the criterion of Eigen::ConjugateGradient).
PcgResult pcg_solve(const SparseMatrixD& A, const Eigen::VectorXd& b, Eigen::VectorXd& x, Multigrid& M,
                    double tolerance, int max_iterations);

}  // namespace loom::physics
