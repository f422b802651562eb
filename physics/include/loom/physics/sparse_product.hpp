#pragma once
// Matrix-vector products with the step's system matrices in parallel. The matrices have a
// symmetric pattern and values that are symmetric up to the assembly's rounding, and they are
// stored by columns, so A x is computed as Aᵀ x: entry i is column i's dot product with x, in
// storage order, written by one thread. The result is the same for any thread count; it differs
// from Eigen's serial A * x (which adds column by column) by rounding only.
#include <Eigen/Sparse>

namespace loom::physics {

// y = Aᵀ x (= A x for a symmetric A); A square, compressed, x of its size.
Eigen::VectorXd symmetric_times(const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& x);

}  // namespace loom::physics
