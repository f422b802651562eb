// symmetric_times: on the implicit step's matrix of a crumpled sheet (which is symmetric to
// rounding) it gives A x to rounding, the same bit for bit for 1, 2 and 3 threads, and refuses
// a vector or matrix of the wrong shape with both sizes.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include <tbb/global_control.h>

#include "loom/core/errors.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/sparse_product.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;

TEST(SparseProduct, GivesTheSymmetricStepMatrixTimesAVectorForAnyThreads) {
  const auto seed = loom::test::test_seed(71);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  State s = loom::test::sheet_state(40, 40, 1.0, 1.0, Material{});
  loom::test::jiggle(s, rng, 0.01);  // bent and stretched elements: projected Hessians
  Integrator integ;
  StepInputs in;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, 0);
  integ.step(s, in);
  const Eigen::SparseMatrix<double>& A = integ.system().matrix();
  ASSERT_GT(A.nonZeros(), 20 * A.rows());
  const Eigen::SparseMatrix<double> At = A.transpose();
  EXPECT_LE((A - At).norm(), 1e-14 * A.norm()) << "the step matrix is not symmetric";
  const Eigen::VectorXd x = loom::test::random_matrix<Eigen::VectorXd>(rng, A.cols());
  const Eigen::VectorXd serial = A * x;
  Eigen::VectorXd reference;
  for (const int threads : {1, 2, 3}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const Eigen::VectorXd y = symmetric_times(A, x);
    EXPECT_LE((y - serial).norm(), 1e-13 * serial.norm()) << "threads " << threads;
    if (reference.size() == 0) reference = y;
    for (Eigen::Index i = 0; i < y.size(); ++i) ASSERT_EQ(y[i], reference[i]) << "threads " << threads << " row " << i;
  }
  try {
    symmetric_times(A, Eigen::VectorXd::Zero(A.cols() - 1));
    ADD_FAILURE() << "a short vector was accepted";
  } catch (const loom::SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("vector of size " + std::to_string(A.cols() - 1)), std::string::npos) << e.what();
  }
  EXPECT_THROW(symmetric_times(Eigen::SparseMatrix<double>(3, 4), Eigen::VectorXd::Zero(4)), loom::SolverError);
}
