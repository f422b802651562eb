#pragma once
// Doubles as integers times a common power of two, for the exact (GMP integer) fallbacks of the
// collision predicates (ccd.cpp, predicates.cpp): every finite double is m 2^e with |m| < 2^53,
// so a set of doubles are integers times 2^s for s the smallest of their exponents, and sums,
// differences and products of those integers are exact without rationals (no gcd).
#include <gmpxx.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace loom::physics::collision {

struct Dyadic {
  std::int64_t mantissa;
  int exponent;  // x = mantissa * 2^exponent
};
// x must be finite. Read from the bits (frexp and ldexp are library calls on the hot path of
// the CCD's coefficients): a normal x is (2^52 + fraction) 2^(biased - 1075), a subnormal one
// fraction 2^-1074.
inline Dyadic dyadic(double x) {
  if (x == 0) return {0, 0};
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::int64_t mantissa = static_cast<std::int64_t>(bits & ((std::uint64_t{1} << 52) - 1));
  int exponent = -1074;
  if (biased != 0) {
    mantissa |= std::int64_t{1} << 52;
    exponent = biased - 1075;
  }
  return {bits >> 63 ? -mantissa : mantissa, exponent};
}
// Sets z = x * 2^-scale (exact; x must be a multiple of 2^scale, i.e. scale <= dyadic(x).exponent).
inline void scaled_integer(mpz_class& z, double x, int scale) {
  const Dyadic d = dyadic(x);
  z = static_cast<long>(d.mantissa);
  if (d.mantissa != 0) mpz_mul_2exp(z.get_mpz_t(), z.get_mpz_t(), static_cast<mp_bitcnt_t>(d.exponent - scale));
}
// The common scale of `count` doubles: the smallest exponent of the nonzero ones (0 if none).
inline int common_scale(const double* x, int count) {
  int scale = 0;
  bool any = false;
  for (int i = 0; i < count; ++i)
    if (x[i] != 0) {
      const int e = dyadic(x[i]).exponent;
      scale = any ? (e < scale ? e : scale) : e;
      any = true;
    }
  return scale;
}

}  // namespace loom::physics::collision
