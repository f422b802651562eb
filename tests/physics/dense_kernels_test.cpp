// multiply_abt (the AVX2 kernel where the processor has it) and the portable loop: C = A Bᵀ
// and C -= A Bᵀ on strided blocks agree with a plain triple loop to rounding for every shape the
// register blocking cuts differently (rows and columns below, at and above its 8 x 4 block, depth
// 0 and up to 70), leave C's entries outside the m x w block alone, and give the same bits when
// the same entries are computed inside a larger block (the supernodal factorisation's chunks
// rely on this).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "loom/physics/dense_kernels.hpp"
#include "test_support.hpp"

using loom::physics::multiply_abt;

TEST(DenseKernels, MultiplyAbtAgreesWithATripleLoopOnEveryBlockShape) {
  const auto seed = loom::test::test_seed(81);
  std::printf("seed %llu kernel %s\n", static_cast<unsigned long long>(seed), loom::physics::multiply_abt_kernel());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const int m : {0, 1, 3, 4, 7, 8, 9, 12, 17, 40})
    for (const int w : {0, 1, 2, 3, 4, 5, 7, 8, 13})
      for (const int k : {0, 1, 3, 16, 70})
        for (const bool subtract : {false, true}) {
          const int lda = m + 3, ldb = w + 5, ldc = m + 2;
          std::vector<double> A(static_cast<std::size_t>(lda) * k), B(static_cast<std::size_t>(ldb) * k),
              C(static_cast<std::size_t>(ldc) * (w + 1));
          for (double& x : A) x = U(rng);
          for (double& x : B) x = U(rng);
          for (double& x : C) x = U(rng);
          const std::vector<double> before = C;
          std::vector<double> portable = C;
          multiply_abt(m, w, k, A.data(), lda, B.data(), ldb, C.data(), ldc, subtract);
          loom::physics::multiply_abt_portable(m, w, k, A.data(), lda, B.data(), ldb, portable.data(), ldc, subtract);
          const std::string at = "m " + std::to_string(m) + " w " + std::to_string(w) + " k " + std::to_string(k) +
                                 (subtract ? " subtract" : "");
          for (int j = 0; j <= w; ++j)
            for (int i = 0; i < ldc; ++i) {
              const std::size_t c = static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * ldc;
              if (i >= m || j >= w) {
                ASSERT_EQ(C[c], before[c]) << at << ": entry (" << i << ", " << j << ") outside the block changed";
                continue;
              }
              double s = 0;
              for (int p = 0; p < k; ++p) s += A[i + static_cast<std::size_t>(p) * lda] * B[j + static_cast<std::size_t>(p) * ldb];
              const double want = subtract ? before[c] - s : s;
              ASSERT_NEAR(C[c], want, 1e-13 * (1 + k)) << at << " entry (" << i << ", " << j << ")";
              ASSERT_NEAR(portable[c], want, 1e-13 * (1 + k)) << at << " portable entry (" << i << ", " << j << ")";
            }
        }
}

TEST(DenseKernels, MultiplyAbtGivesTheSameBitsInsideALargerBlock) {
  const auto seed = loom::test::test_seed(82);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  const int m = 45, w = 23, k = 37;
  std::vector<double> A(static_cast<std::size_t>(m) * k);
  for (double& x : A) x = U(rng);
  std::vector<double> whole(static_cast<std::size_t>(m) * w);
  multiply_abt(m, w, k, A.data(), m, A.data(), m, whole.data(), m, false);  // A Aᵀ, first w columns
  // the block from row r0 and column c0 on, computed alone
  for (const int r0 : {0, 1, 5, 8, 13})
    for (const int c0 : {0, 2, 4, 9}) {
      const int mm = m - r0, ww = w - c0;
      std::vector<double> part(static_cast<std::size_t>(mm) * ww);
      multiply_abt(mm, ww, k, A.data() + r0, m, A.data() + c0, m, part.data(), mm, false);
      for (int j = 0; j < ww; ++j)
        for (int i = 0; i < mm; ++i)
          ASSERT_EQ(part[i + static_cast<std::size_t>(j) * mm], whole[r0 + i + static_cast<std::size_t>(c0 + j) * m])
              << "block at (" << r0 << ", " << c0 << ") entry (" << i << ", " << j << ")";
    }
}
