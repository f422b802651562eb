// multiply_abt (dense_kernels.hpp): register-blocked C = A Bᵀ. The AVX2 kernel keeps an 8 x 4
// block of C in eight registers and reads A's column segment once per p; its edges use the
// same per-entry sums with scalar FMA.
#include "loom/physics/dense_kernels.hpp"

#include <cmath>
#include <cstddef>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define LOOM_HAVE_AVX2_KERNEL 1
#endif

namespace loom::physics {

namespace {
using Index = std::ptrdiff_t;

void abt_portable(int m, int w, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
                  bool subtract) {
  for (int j = 0; j < w; ++j)
    for (int i = 0; i < m; ++i) {
      double s = 0;
      for (int p = 0; p < k; ++p) s += A[i + static_cast<Index>(p) * lda] * B[j + static_cast<Index>(p) * ldb];
      double& c = C[i + static_cast<Index>(j) * ldc];
      c = subtract ? c - s : s;
    }
}

#ifdef LOOM_HAVE_AVX2_KERNEL
// Four entries of C from c on: v, or their values minus v.
__attribute__((target("avx2,fma"))) inline void store4(double* c, __m256d v, bool subtract) {
  _mm256_storeu_pd(c, subtract ? _mm256_sub_pd(_mm256_loadu_pd(c), v) : v);
}

// Columns j..j+JW-1 of C: rows in blocks of 8 (2 x JW registers), then 4, then one by one.
template <int JW>
__attribute__((target("avx2,fma"))) inline void abt_columns(int m, int j, int k, const double* A, int lda,
                                                            const double* B, int ldb, double* C, int ldc,
                                                            bool subtract) {

  int i = 0;
  for (; i + 8 <= m; i += 8) {
    __m256d c0[JW], c1[JW];
#pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) c0[q] = c1[q] = _mm256_setzero_pd();
    for (int p = 0; p < k; ++p) {
      const double* a = A + i + static_cast<Index>(p) * lda;
      const double* b = B + j + static_cast<Index>(p) * ldb;
      const __m256d a0 = _mm256_loadu_pd(a), a1 = _mm256_loadu_pd(a + 4);
  #pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) {
        const __m256d bq = _mm256_broadcast_sd(b + q);
        c0[q] = _mm256_fmadd_pd(a0, bq, c0[q]);
        c1[q] = _mm256_fmadd_pd(a1, bq, c1[q]);
      }
    }
#pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) {
      store4(C + i + static_cast<Index>(j + q) * ldc, c0[q], subtract);
      store4(C + i + 4 + static_cast<Index>(j + q) * ldc, c1[q], subtract);
    }
  }
  for (; i + 4 <= m; i += 4) {
    __m256d c[JW];
#pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) c[q] = _mm256_setzero_pd();
    for (int p = 0; p < k; ++p) {
      const __m256d a = _mm256_loadu_pd(A + i + static_cast<Index>(p) * lda);
      const double* b = B + j + static_cast<Index>(p) * ldb;
  #pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) c[q] = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b + q), c[q]);
    }
#pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) store4(C + i + static_cast<Index>(j + q) * ldc, c[q], subtract);
  }
  for (; i < m; ++i)
#pragma GCC unroll 4
    for (int q = 0; q < JW; ++q) {
      double s = 0;
      for (int p = 0; p < k; ++p) s = std::fma(A[i + static_cast<Index>(p) * lda], B[j + q + static_cast<Index>(p) * ldb], s);
      double& c = C[i + static_cast<Index>(j + q) * ldc];
      c = subtract ? c - s : s;
    }
}

__attribute__((target("avx2,fma"))) void abt_avx2(int m, int w, int k, const double* A, int lda, const double* B,
                                                  int ldb, double* C, int ldc, bool subtract) {
  int j = 0;
  for (; j + 4 <= w; j += 4) abt_columns<4>(m, j, k, A, lda, B, ldb, C, ldc, subtract);
  switch (w - j) {
    case 3: abt_columns<3>(m, j, k, A, lda, B, ldb, C, ldc, subtract); break;
    case 2: abt_columns<2>(m, j, k, A, lda, B, ldb, C, ldc, subtract); break;
    case 1: abt_columns<1>(m, j, k, A, lda, B, ldb, C, ldc, subtract); break;
    default: break;
  }
}

bool has_avx2_fma() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#endif
}  // namespace

void multiply_abt(int m, int w, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
                  bool subtract) {
#ifdef LOOM_HAVE_AVX2_KERNEL
  if (has_avx2_fma()) return abt_avx2(m, w, k, A, lda, B, ldb, C, ldc, subtract);
#endif
  abt_portable(m, w, k, A, lda, B, ldb, C, ldc, subtract);
}

void multiply_abt_portable(int m, int w, int k, const double* A, int lda, const double* B, int ldb, double* C,
                           int ldc, bool subtract) {
  abt_portable(m, w, k, A, lda, B, ldb, C, ldc, subtract);
}

const char* multiply_abt_kernel() {
#ifdef LOOM_HAVE_AVX2_KERNEL
  if (has_avx2_fma()) return "avx2_fma";
#endif
  return "portable";
}

}  // namespace loom::physics
