#pragma once
// The dense product at the heart of the supernodal factorisation's updates, C = A Bᵀ, on
// column-major blocks that are views into the factor (no packing). Eigen-free: the kernel is
// compiled for AVX2 with FMA and chosen at run time when the processor has them, with a portable
// loop otherwise. Each entry of C is one sum over p in increasing order, so C depends on the
// machine's instruction set only, never on threads.
namespace loom::physics {

// C = A Bᵀ, or C -= A Bᵀ with `subtract` (each entry minus its whole sum), for C m x w
// (column-major, leading dimension ldc), A m x k (leading dimension lda) and B w x k (ldb).
void multiply_abt(int m, int w, int k, const double* A, int lda, const double* B, int ldb, double* C, int ldc,
                  bool subtract);

// The portable loop alone (what multiply_abt runs without AVX2), for comparing the two.
void multiply_abt_portable(int m, int w, int k, const double* A, int lda, const double* B, int ldb, double* C,
                           int ldc, bool subtract);

// Which kernel multiply_abt runs on this machine: "avx2_fma" or "portable".
const char* multiply_abt_kernel();

}  // namespace loom::physics
