// symmetric_times (sparse_product.hpp): one dot product per column, columns in parallel.
#include "loom/physics/sparse_product.hpp"

#include <string>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::physics {

namespace {
constexpr std::size_t kColumnsPerChunk = 1024;  // a column is about 30 entries
}

Eigen::VectorXd symmetric_times(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& x) {
  if (A.rows() != A.cols() || x.size() != A.cols() || !A.isCompressed())
    throw SolverError("matrix-vector product: a " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                      (A.isCompressed() ? "" : " uncompressed") + " matrix and a vector of size " +
                      std::to_string(x.size()));
  Eigen::VectorXd y(A.cols());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* value = A.valuePtr();
  core::parallel_for(
      static_cast<std::size_t>(A.cols()),
      [&](std::size_t c) {
        double s = 0;
        for (int k = outer[c]; k < outer[c + 1]; ++k) s += value[k] * x[inner[k]];
        y[static_cast<Eigen::Index>(c)] = s;
      },
      kColumnsPerChunk);
  return y;
}

}  // namespace loom::physics
