// CHOLMOD supernodal Cholesky behind a small interface (see cholmod_solver.hpp).
#include "loom/physics/cholmod_solver.hpp"

#include <cholmod.h>
#include <omp.h>

#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

namespace {
// Serialises the OpenMP parallel regions opened inside CHOLMOD for the guard's lifetime: with
// max-active-levels 0 every region is inactive and runs on the encountering thread.
class OpenMpSerial {
 public:
  explicit OpenMpSerial(bool active) : active_(active) {
    if (!active_) return;
    saved_ = omp_get_max_active_levels();
    omp_set_max_active_levels(0);
  }
  ~OpenMpSerial() {
    if (active_) omp_set_max_active_levels(saved_);
  }
  OpenMpSerial(const OpenMpSerial&) = delete;
  OpenMpSerial& operator=(const OpenMpSerial&) = delete;

 private:
  bool active_;
  int saved_ = 0;
};
}  // namespace

struct CholmodSolver::Impl {
  cholmod_common common;
  cholmod_factor* factor = nullptr;
  bool openmp = false;
  Impl() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    // Nested dissection (METIS on the graph, constrained minimum degree inside): on cloth
    // meshes it leaves 10-25% fewer flops than AMD (80x80 hanging sheet: 7.0e8 against 9.1e8).
    common.nmethods = 1;
    common.method[0].ordering = CHOLMOD_NESDIS;
    common.print = 0;  // library code never prints
    common.error_handler = nullptr;
  }
  ~Impl() {
    if (factor) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }
  // A view of Eigen's compressed column storage (no copy), lower triangle used.
  cholmod_sparse view(const Eigen::SparseMatrix<double>& A) const {
    cholmod_sparse s{};
    s.nrow = static_cast<std::size_t>(A.rows());
    s.ncol = static_cast<std::size_t>(A.cols());
    s.nzmax = static_cast<std::size_t>(A.nonZeros());
    s.p = const_cast<int*>(A.outerIndexPtr());
    s.i = const_cast<int*>(A.innerIndexPtr());
    s.x = const_cast<double*>(A.valuePtr());
    s.stype = -1;
    s.itype = CHOLMOD_INT;
    s.xtype = CHOLMOD_REAL;
    s.dtype = CHOLMOD_DOUBLE;
    s.sorted = 1;
    s.packed = 1;
    return s;
  }
  void check(const char* what) const {
    if (common.status < CHOLMOD_OK)
      throw SolverError(std::string("CHOLMOD ") + what + " failed (status " + std::to_string(common.status) + ")");
  }
};

CholmodSolver::CholmodSolver(bool openmp) : impl_(std::make_unique<Impl>()) { impl_->openmp = openmp; }
CholmodSolver::~CholmodSolver() = default;

void CholmodSolver::analyze(const Eigen::SparseMatrix<double>& A) {
  if (!A.isCompressed() || A.rows() != A.cols()) throw SolverError("CHOLMOD: the matrix must be square and compressed");
  if (impl_->factor) cholmod_free_factor(&impl_->factor, &impl_->common);
  cholmod_sparse s = impl_->view(A);
  const OpenMpSerial serial(!impl_->openmp);
  impl_->factor = cholmod_analyze(&s, &impl_->common);
  impl_->check("analysis");
  if (!impl_->factor) throw SolverError("CHOLMOD analysis failed");
}

bool CholmodSolver::analyzed() const { return impl_->factor != nullptr; }
bool CholmodSolver::openmp() const { return impl_->openmp; }

long CholmodSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  if (!impl_->factor) throw SolverError("CHOLMOD: factorize before analyze");
  cholmod_sparse s = impl_->view(A);
  {
    const OpenMpSerial serial(!impl_->openmp);
    cholmod_factorize(&s, impl_->factor, &impl_->common);
  }
  if (impl_->common.status == CHOLMOD_NOT_POSDEF) {
    const std::size_t k = impl_->factor->minor;  // column of the permuted matrix
    const int* perm = static_cast<const int*>(impl_->factor->Perm);
    return perm && k < impl_->factor->n ? perm[k] : static_cast<long>(k);
  }
  impl_->check("factorisation");
  return -1;
}

Eigen::VectorXd CholmodSolver::solve(const Eigen::VectorXd& b) const {
  if (!impl_->factor) throw SolverError("CHOLMOD: solve before factorize");
  cholmod_dense d{};
  d.nrow = static_cast<std::size_t>(b.size());
  d.ncol = 1;
  d.nzmax = d.nrow;
  d.d = d.nrow;
  d.x = const_cast<double*>(b.data());
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* x = nullptr;
  {
    const OpenMpSerial serial(!impl_->openmp);
    x = cholmod_solve(CHOLMOD_A, impl_->factor, &d, &impl_->common);
  }
  impl_->check("solve");
  if (!x) throw SolverError("CHOLMOD solve failed");
  Eigen::VectorXd out = Eigen::Map<const Eigen::VectorXd>(static_cast<const double*>(x->x), b.size());
  cholmod_free_dense(&x, &impl_->common);
  return out;
}

double CholmodSolver::factor_nonzeros() const { return impl_->common.lnz; }
double CholmodSolver::factor_flops() const { return impl_->common.fl; }

}  // namespace loom::physics
