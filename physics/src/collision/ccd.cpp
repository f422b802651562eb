// Inclusion-based continuous collision detection with certified corner signs (see ccd.hpp).
#include "loom/physics/collision/ccd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gmpxx.h>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "dyadic.hpp"

namespace loom::physics::collision {
namespace {

enum class Kind { VertexFace, EdgeEdge };

// The four moving points of a pair: x[k][time][coordinate].
struct Pair {
  Kind kind;
  double x[4][2][3];
};

// Coordinate c of the separation vector is F = c0 + ct t + u (cu + ctu t) + v (cv + ctv t), the
// same six monomials for both kinds:
//   EE: F = (1-u) a0(t) + u a1(t) - (1-v) b0(t) - v b1(t)
//   VF: F = p(t) - (1-u-v) f0(t) - u f1(t) - v f2(t)
// Each coefficient is a signed sum of at most four input doubles.
enum Coefficient { C0, CT, CU, CTU, CV, CTV, kCoefficients };
struct Term {
  double value;  // sign: +1 or -1 for each input in `index`
  int count;
  int point[4], time[4];
  double sign[4];
};

void coefficient_terms(Kind kind, Term terms[kCoefficients]) {
  auto make = [](std::initializer_list<std::tuple<int, int, double>> list) {
    Term t{0, 0, {}, {}, {}};
    for (const auto& [k, s, sg] : list) t.point[t.count] = k, t.time[t.count] = s, t.sign[t.count] = sg, ++t.count;
    return t;
  };
  if (kind == Kind::EdgeEdge) {  // points a0, a1, b0, b1
    terms[C0] = make({{0, 0, 1}, {2, 0, -1}});
    terms[CT] = make({{0, 1, 1}, {0, 0, -1}, {2, 1, -1}, {2, 0, 1}});
    terms[CU] = make({{1, 0, 1}, {0, 0, -1}});
    terms[CTU] = make({{1, 1, 1}, {1, 0, -1}, {0, 1, -1}, {0, 0, 1}});
    terms[CV] = make({{2, 0, 1}, {3, 0, -1}});
    terms[CTV] = make({{2, 1, 1}, {2, 0, -1}, {3, 1, -1}, {3, 0, 1}});
  } else {  // points p, f0, f1, f2
    terms[C0] = make({{0, 0, 1}, {1, 0, -1}});
    terms[CT] = make({{0, 1, 1}, {0, 0, -1}, {1, 1, -1}, {1, 0, 1}});
    terms[CU] = make({{1, 0, 1}, {2, 0, -1}});
    terms[CTU] = make({{1, 1, 1}, {1, 0, -1}, {2, 1, -1}, {2, 0, 1}});
    terms[CV] = make({{1, 0, 1}, {3, 0, -1}});
    terms[CTV] = make({{1, 1, 1}, {1, 0, -1}, {3, 1, -1}, {3, 0, 1}});
  }
}

// Exact sum with Knuth's two-sum; `exact` is cleared if any rounding happened.
inline double two_sum(double a, double b, bool& exact) {
  const double s = a + b, bb = s - a;
  if ((a - (s - bb)) + (b - bb) != 0) exact = false;
  return s;
}

// Parameters t, u, v are multiples of 2^-50 (at most 50 bisections).
constexpr int kParameterBits = 50;

// The exact fast paths below (error-free products and sums in doubles, zero magnitudes meaning
// exact zeros) assume IEEE arithmetic with gradual underflow, as the filter's bounds do: no
// flush-to-zero or denormals-are-zero mode (Loom never sets them; -ffast-math code loaded into
// the process could).
// a b, with `exact` cleared unless it is error-free: checked with fma; a product of nonzero
// factors that is zero or below 2^-960 counts as inexact (its error may not be representable).
inline double exact_product(double a, double b, bool& exact) {
  const double p = a * b;
  if (p == 0 ? a != 0 && b != 0 : !(std::fabs(p) >= 0x1p-960) || std::fma(a, b, -p) != 0) exact = false;
  return p;
}

// Inputs spanning at most this many bits (from the lowest set bit to the highest) are summed in
// 128-bit integers: each term is below 2^120, a sum of four below 2^122.
constexpr int kInt128Span = 120;

// sum 2^scale truncated (toward zero) to 53 significant bits, as mpz_get_d_2exp truncates:
// relative error below 2u.
inline double truncated_double(__int128 sum, int scale, bool& exact) {
  if (sum == 0) return 0.0;
  const bool negative = sum < 0;
  const unsigned __int128 a = negative ? -static_cast<unsigned __int128>(sum) : static_cast<unsigned __int128>(sum);
  const std::uint64_t high = static_cast<std::uint64_t>(a >> 64);
  const int bits = high != 0 ? 128 - __builtin_clzll(high) : 64 - __builtin_clzll(static_cast<std::uint64_t>(a));
  const int shift = bits > 53 ? bits - 53 : 0;
  if (shift > 0 && (a & ((static_cast<unsigned __int128>(1) << shift) - 1)) != 0) exact = false;
  const double v = std::ldexp(static_cast<double>(static_cast<std::uint64_t>(a >> shift)), shift + scale);
  return negative ? -v : v;
}

// The separation polynomial of a pair: coefficients rounded to doubles (for the filter) and
// exact (for the fallback, computed on first use) as integers K times 2^scale; every input
// coordinate is a multiple of 2^scale.
struct Polynomial {
  double rounded[3][kCoefficients];  // rounded coefficients (to nearest or toward zero)
  bool filter_ok = true;           // no coefficient near underflow or overflow
  bool coefficients_exact[3];      // coordinate c's rounded coefficients are its exact ones
  bool have_exact = false;
  int scale = 0;
  mpz_class exact[3][kCoefficients];
  mpz_class T, U, V, a, b, w, sum, n_int, total, value;  // scratch, reused to avoid allocations
  Term terms[kCoefficients];
  const Pair* pair = nullptr;

  // Extra separating directions, each scaled so its largest component is 1 (any fixed direction
  // is valid; a zero one is skipped): the face normal (VF) or the edges' cross product (EE) at
  // t = 0 and t = 1, and the direction between the primitives' closest points at t = 0 and
  // t = 1. The last two exclude at the root box most candidates of a broad phase (neighbours a
  // few triangles apart in a cloth, separated in its plane, where no coordinate axis nor plane
  // normal separates them).
  std::vector<Eigen::Vector3d> directions;

  // Sets the polynomial of pair q (kept by pointer). A Polynomial is reused from pair to pair
  // (solve's per-thread workspace) so that its GMP integers and vectors keep their storage: a
  // fresh one per pair spent most of the uniform sheet's CCD time in malloc and free.
  void reset(const Pair& q) {
    pair = &q;
    filter_ok = true;
    for (bool& e : coefficients_exact) e = true;
    have_exact = false;
    scale = 0;
    directions.clear();
    coefficient_terms(q.kind, terms);
    auto add = [&](const Eigen::Vector3d& n) {
      const double m = n.cwiseAbs().maxCoeff();
      if (m > 0 && std::isfinite(m) && n.allFinite()) directions.push_back(n / m);
    };
    for (int s = 0; s < 2; ++s) {
      Eigen::Vector3d x[4];
      for (int k = 0; k < 4; ++k) x[k] = Eigen::Vector3d(q.x[k][s][0], q.x[k][s][1], q.x[k][s][2]);
      add(q.kind == Kind::VertexFace ? (x[2] - x[1]).cross(x[3] - x[1]) : (x[1] - x[0]).cross(x[3] - x[2]));
      if (q.kind == Kind::VertexFace) {
        const Eigen::Vector3d w = closest_point_triangle(x[0], x[1], x[2], x[3]);
        add(x[0] - (w[0] * x[1] + w[1] * x[2] + w[2] * x[3]));
      } else {
        const Eigen::Vector2d st = closest_points_segments(x[0], x[1], x[2], x[3]);
        add((x[0] + st[0] * (x[1] - x[0])) - (x[2] + st[1] * (x[3] - x[2])));
      }
    }
    // The inputs as integers times 2^lo: when they span at most kInt128Span bits, every
    // coefficient (a signed sum of at most four of them) is summed exactly in 128-bit integers
    // and truncated to a double, the value the GMP path below gives, without GMP.
    Dyadic d[4][2][3];
    int lo = std::numeric_limits<int>::max(), hi = std::numeric_limits<int>::min();
    for (int k = 0; k < 4; ++k)
      for (int s = 0; s < 2; ++s)
        for (int c = 0; c < 3; ++c) {
          d[k][s][c] = dyadic(q.x[k][s][c]);
          if (d[k][s][c].mantissa == 0) continue;
          lo = std::min(lo, d[k][s][c].exponent);
          hi = std::max(hi, d[k][s][c].exponent + 53);
        }
    const bool int128 = lo > hi || hi - lo <= kInt128Span;
    for (int c = 0; c < 3; ++c)
      for (int m = 0; m < kCoefficients; ++m) {
        const Term& t = terms[m];
        if (int128) {
          __int128 sum = 0;
          for (int i = 0; i < t.count; ++i) {
            const Dyadic& x = d[t.point[i]][t.time[i]][c];
            if (x.mantissa == 0) continue;
            // the magnitude is shifted (a left shift of a negative value is undefined), then signed
            const std::uint64_t magnitude =
                x.mantissa < 0 ? std::uint64_t(0) - static_cast<std::uint64_t>(x.mantissa) : static_cast<std::uint64_t>(x.mantissa);
            const __int128 z = static_cast<__int128>(static_cast<unsigned __int128>(magnitude) << (x.exponent - lo));
            sum += (t.sign[i] > 0) == (x.mantissa > 0) ? z : -z;
          }
          bool exact = true;
          const double v = truncated_double(sum, lo, exact);
          rounded[c][m] = v;
          const double a = std::fabs(v);
          if (a != 0 && (a < 0x1p-900 || a > 0x1p900)) filter_ok = false;
          coefficients_exact[c] &= exact && (a == 0 || a >= 0x1p-900);  // ldexp did not round
          continue;
        }
        bool exact_sum = true;
        double v = two_sum(t.sign[0] * q.x[t.point[0]][t.time[0]][c], t.sign[1] * q.x[t.point[1]][t.time[1]][c], exact_sum);
        if (t.count == 4) {
          const double w = two_sum(t.sign[2] * q.x[t.point[2]][t.time[2]][c],
                                   t.sign[3] * q.x[t.point[3]][t.time[3]][c], exact_sum);
          v = two_sum(v, w, exact_sum);
        }
        coefficients_exact[c] &= exact_sum && std::isfinite(v);
        if (!exact_sum || !std::isfinite(v)) {
          compute_exact();
          long e;
          const double f = mpz_get_d_2exp(&e, exact[c][m].get_mpz_t());  // truncated: error below 2u
          v = std::ldexp(f, static_cast<int>(e) + scale);
        }
        rounded[c][m] = v;
        const double a = std::fabs(v);
        if (a != 0 && (a < 0x1p-900 || a > 0x1p900)) filter_ok = false;
      }
  }

  void compute_exact() {
    if (have_exact) return;
    scale = 0;
    bool any = false;
    for (int k = 0; k < 4; ++k)
      for (int s = 0; s < 2; ++s)
        for (int c = 0; c < 3; ++c)
          if (pair->x[k][s][c] != 0) {
            const int e = dyadic(pair->x[k][s][c]).exponent;
            scale = any ? std::min(scale, e) : e;
            any = true;
          }
    mpz_class& x = a;  // scratch
    for (int c = 0; c < 3; ++c)
      for (int m = 0; m < kCoefficients; ++m) {
        const Term& t = terms[m];
        mpz_class& v = exact[c][m];
        v = 0;
        for (int i = 0; i < t.count; ++i) {
          scaled_integer(x, pair->x[t.point[i]][t.time[i]][c], scale);
          if (t.sign[i] > 0) v += x;
          else v -= x;
        }
      }
    have_exact = true;
  }

  // Sets `out` to F_c(t, u, v) 2^(-scale + 2 kParameterBits), an integer with the sign of F_c:
  // with t = T 2^-50 (and so on), F 2^(100-scale) = (K0 2^50 + KT T) 2^50 + (KU 2^50 + KTU T) U
  // + (KV 2^50 + KTV T) V.
  void exact_value(int c, mpz_class& out) {
    const auto& e = exact[c];
    a = e[C0];
    mpz_mul_2exp(a.get_mpz_t(), a.get_mpz_t(), kParameterBits);
    a += e[CT] * T;
    mpz_mul_2exp(out.get_mpz_t(), a.get_mpz_t(), kParameterBits);
    b = e[CU];
    mpz_mul_2exp(b.get_mpz_t(), b.get_mpz_t(), kParameterBits);
    b += e[CTU] * T;
    out += b * U;
    w = e[CV];
    mpz_mul_2exp(w.get_mpz_t(), w.get_mpz_t(), kParameterBits);
    w += e[CTV] * T;
    out += w * V;
  }

  void set_parameters(double t, double u, double v) {
    compute_exact();
    T = static_cast<long>(std::ldexp(t, kParameterBits));
    U = static_cast<long>(std::ldexp(u, kParameterBits));
    V = static_cast<long>(std::ldexp(v, kParameterBits));
  }

  // F_c(t, u, v) evaluated in doubles as the filter evaluates it, when that evaluation is
  // exact: the coefficients are exact and every product and sum is error-free (checked with
  // fma and two-sum; a product of nonzero factors below 2^-960 or zero counts as inexact, since
  // its error may not be representable). Then its sign is F_c's without GMP: grid-aligned
  // meshes give many exact zeros at box corners, which the relative filter cannot certify.
  bool exact_in_doubles(int c, double t, double u, double v, double& out) const {
    if (!filter_ok || !coefficients_exact[c]) return false;
    const double* k = rounded[c];
    bool ok = true;
    auto mul = [&ok](double a, double b) { return exact_product(a, b, ok); };
    auto add = [&ok](double a, double b) { return two_sum(a, b, ok); };
    const double g0 = add(k[C0], mul(k[CT], t)), gu = add(k[CU], mul(k[CTU], t)), gv = add(k[CV], mul(k[CTV], t));
    out = add(g0, add(mul(gu, u), mul(gv, v)));
    return ok;
  }

  // n . F(t, u, v) the same way: exact when every F_c that n weighs is exact in doubles and the
  // products and sums are error-free (axis-aligned and other short directions of grid meshes).
  bool exact_direction_in_doubles(const Eigen::Vector3d& n, double t, double u, double v, double& out) const {
    bool ok = true;
    out = 0;
    for (int c = 0; c < 3 && ok; ++c) {
      if (n[c] == 0) continue;
      double f;
      if (!exact_in_doubles(c, t, u, v, f)) return false;
      out = two_sum(out, exact_product(n[c], f, ok), ok);
    }
    return ok;
  }

  int exact_sign(int c, double t, double u, double v) {
    set_parameters(t, u, v);
    exact_value(c, sum);
    return sgn(sum);
  }

  // Sign of n . F(t, u, v): n's components as integers times a common power of two.
  int exact_direction_sign(const Eigen::Vector3d& n, double t, double u, double v) {
    set_parameters(t, u, v);
    int n_scale = 0;
    bool any = false;
    for (int c = 0; c < 3; ++c)
      if (n[c] != 0) n_scale = any ? std::min(n_scale, dyadic(n[c]).exponent) : dyadic(n[c]).exponent, any = true;
    total = 0;
    for (int c = 0; c < 3; ++c) {
      if (n[c] == 0) continue;
      exact_value(c, value);
      scaled_integer(n_int, n[c], n_scale);
      total += n_int * value;
    }
    return sgn(total);
  }
};

// Forward error of the evaluation below: at most 5 rounded operations on any path from a
// coefficient to the result plus the coefficient's own rounding (relative error < 2u), so
// |computed - exact| <= ~7u * S where S is the same expression on absolute values (Higham,
// Accuracy and Stability of Numerical Algorithms, §3.1); the computed S is >= (1 - gamma_5) S,
// and no product underflows (coefficients are in [2^-900, 2^900] or zero, t, u, v >= 2^-50 or
// zero). When the computed S is 0 every term is exactly zero, so the value is exactly 0.
constexpr double kUnitRoundoff = 0x1p-53;
constexpr double kRelativeBound = 10.0 * kUnitRoundoff;
constexpr double kDirectionBound = 16.0 * kUnitRoundoff;
constexpr double kTinyAbsolute = 1e-300;

// A box of parameters: dimension 0 is t, 1 is u, 2 is v. Corner i takes hi in dimension d when
// bit d of i is set.
struct Box {
  double lo[3], hi[3];
  int depth[3];
  std::int64_t sequence;
  int total_depth() const { return depth[0] + depth[1] + depth[2]; }
};

// Earliest t first; among equal t, the deeper (smaller) box; then creation order.
struct LaterFirst {
  bool operator()(const Box& a, const Box& b) const {
    if (a.lo[0] != b.lo[0]) return a.lo[0] > b.lo[0];
    if (a.total_depth() != b.total_depth()) return a.total_depth() < b.total_depth();
    return a.sequence > b.sequence;
  }
};

inline double corner(const Box& b, int i, int d) { return (i >> d) & 1 ? b.hi[d] : b.lo[d]; }

// Evaluates the 8 corners of `b`; true when some coordinate has all 8 corner values of one
// certified strict sign, so the box's image misses the origin.
bool excluded(Polynomial& poly, const Box& b, const CcdParams& params, double values[3][8], CcdResult& stats) {
  bool exclude = false;
  double magnitudes[3][8];
  for (int c = 0; c < 3; ++c) {
    const double* k = poly.rounded[c];
    int sign[8];
    bool positive = false, negative = false, unknown = false;
    for (int it = 0; it < 2; ++it) {
      const double t = it ? b.hi[0] : b.lo[0];
      const double g0 = k[C0] + k[CT] * t, gu = k[CU] + k[CTU] * t, gv = k[CV] + k[CTV] * t;
      const double m0 = std::fabs(k[C0]) + std::fabs(k[CT]) * t, mu = std::fabs(k[CU]) + std::fabs(k[CTU]) * t,
                   mv = std::fabs(k[CV]) + std::fabs(k[CTV]) * t;
      for (int iu = 0; iu < 2; ++iu)
        for (int iv = 0; iv < 2; ++iv) {
          const double u = iu ? b.hi[1] : b.lo[1], v = iv ? b.hi[2] : b.lo[2];
          const int i = it | iu << 1 | iv << 2;
          const double value = g0 + (gu * u + gv * v);
          const double magnitude = m0 + (mu * u + mv * v);
          values[c][i] = value;
          magnitudes[c][i] = magnitude;
          sign[i] = 2;  // undecided
          if (!params.exact_only && poly.filter_ok) {
            const double bound = kRelativeBound * magnitude;
            if (value > bound) sign[i] = 1;
            else if (value < -bound) sign[i] = -1;
            else if (magnitude == 0) sign[i] = 0;
          }
          positive |= sign[i] == 1;
          negative |= sign[i] == -1;
          unknown |= sign[i] == 2;
        }
    }
    if (exclude || (positive && negative)) continue;  // values still needed for the widths
    bool zero = false;
    for (int i = 0; i < 8; ++i) zero |= sign[i] == 0;
    for (int i = 0; i < 8 && unknown && !zero && !(positive && negative); ++i) {
      if (sign[i] != 2) continue;
      double exact_value;
      if (!params.exact_only && poly.exact_in_doubles(c, corner(b, i, 0), corner(b, i, 1), corner(b, i, 2), exact_value)) {
        sign[i] = (exact_value > 0) - (exact_value < 0);
      } else {
        ++stats.exact_signs;
        sign[i] = poly.exact_sign(c, corner(b, i, 0), corner(b, i, 1), corner(b, i, 2));
      }
      positive |= sign[i] == 1;
      negative |= sign[i] == -1;
      zero |= sign[i] == 0;
    }
    if (!zero && positive != negative) exclude = true;
  }
  if (exclude) return true;
  // The same test along the pair's plane normals (any fixed direction n works: n . F is
  // multilinear too). Sign of n . F at a corner: the coordinates' errors weighted by |n_c| plus
  // the rounding of the dot product, below 16u sum_c |n_c| S_c (|n_c| <= 1; kTinyAbsolute
  // covers underflowing products); undecided signs are decided exactly.
  for (const Eigen::Vector3d& n : poly.directions) {
    bool positive = false, negative = false, zero = false;
    int sign[8];
    for (int i = 0; i < 8; ++i) {
      sign[i] = 2;
      if (!params.exact_only && poly.filter_ok) {
        const double value = n[0] * values[0][i] + n[1] * values[1][i] + n[2] * values[2][i];
        const double bound = kDirectionBound * (std::fabs(n[0]) * magnitudes[0][i] + std::fabs(n[1]) * magnitudes[1][i] +
                                                std::fabs(n[2]) * magnitudes[2][i]) + kTinyAbsolute;
        if (value > bound) sign[i] = 1;
        else if (value < -bound) sign[i] = -1;
        else {
          // Every coordinate that n weighs is exactly zero at the corner (a zero magnitude
          // means so, as in the coordinate test above), so n . F is exactly zero there: the
          // direction cannot exclude the box (a flat sheet's normal, F_z identically zero).
          bool all_zero = true;
          for (int c = 0; c < 3; ++c) all_zero &= n[c] == 0 || magnitudes[c][i] == 0;
          if (all_zero) sign[i] = 0;
        }
      }
      positive |= sign[i] == 1;
      negative |= sign[i] == -1;
      zero |= sign[i] == 0;
      if ((positive && negative) || zero) break;
    }
    for (int i = 0; i < 8 && !zero && !(positive && negative); ++i) {
      if (sign[i] != 2) continue;
      double exact_value;
      if (!params.exact_only &&
          poly.exact_direction_in_doubles(n, corner(b, i, 0), corner(b, i, 1), corner(b, i, 2), exact_value)) {
        sign[i] = (exact_value > 0) - (exact_value < 0);
      } else {
        ++stats.exact_signs;
        sign[i] = poly.exact_direction_sign(n, corner(b, i, 0), corner(b, i, 1), corner(b, i, 2));
      }
      positive |= sign[i] == 1;
      negative |= sign[i] == -1;
      zero |= sign[i] == 0;
    }
    if (!zero && positive != negative) return true;
  }
  return false;
}

enum class Verdict { Excluded, Accepted, Split };

// Classifies a box: excluded, accepted as a contact (image narrower than the tolerance, or no
// parameter left to split), or to be split (`split` is the parameter along which the corner
// images move most).
Verdict classify(Polynomial& poly, const Box& b, const CcdParams& params, CcdResult& stats, int& split,
                 double time_weight) {
  double values[3][8];
  if (excluded(poly, b, params, values, stats)) return Verdict::Excluded;
  double width = 0;
  for (int c = 0; c < 3; ++c) {
    double lo = values[c][0], hi = values[c][0];
    for (int i = 1; i < 8; ++i) lo = std::fmin(lo, values[c][i]), hi = std::fmax(hi, values[c][i]);
    width = std::fmax(width, hi - lo);
  }
  split = -1;
  double best = -1;
  for (int d = 0; d < 3; ++d) {
    if (b.depth[d] >= params.max_depth) continue;
    double change = 0;
    for (int i = 0; i < 8; ++i)
      if (!((i >> d) & 1))
        for (int c = 0; c < 3; ++c) change = std::fmax(change, std::fabs(values[c][i | (1 << d)] - values[c][i]));
    if (d == 0) change *= time_weight;
    if (change > best) best = change, split = d;
  }
  return width < params.tolerance || split < 0 ? Verdict::Accepted : Verdict::Split;
}

// The two halves of `b` along `split` (earlier/lower half first); vertex-face boxes that miss
// the triangle u + v <= 1 are dropped (the sum of two corners is exact).
int halves(const Box& b, int split, Kind kind, std::int64_t& sequence, Box out[2]) {
  const double mid = 0.5 * (b.lo[split] + b.hi[split]);
  int n = 0;
  for (int half = 0; half < 2; ++half) {
    Box child = b;
    (half ? child.lo[split] : child.hi[split]) = mid;
    ++child.depth[split];
    child.sequence = sequence++;
    if (kind == Kind::VertexFace && child.lo[1] + child.lo[2] > 1) continue;
    out[n++] = child;
  }
  return n;
}

void set_contact(const Box& b, Kind kind, CcdResult& r) {
  r.toi = b.lo[0];
  r.u = 0.5 * (b.lo[1] + b.hi[1]);
  r.v = 0.5 * (b.lo[2] + b.hi[2]);
  if (kind == Kind::VertexFace && r.u + r.v > 1) {
    const double excess = 0.5 * (r.u + r.v - 1);
    r.u -= excess, r.v -= excess;
  }
}

CcdResult solve(const Pair& q, const CcdParams& params) {
  if (!(params.tolerance > 0) || params.max_depth < 1 || params.max_depth > 50 || params.max_boxes < 1 ||
      params.toi_boxes < 0 || !(params.toi_time_bias > 0))
    throw ConfigError("ccd", "tolerance must be > 0, max_depth in [1, 50], max_boxes >= 1, toi_boxes >= 0, "
                             "toi_time_bias > 0");
  for (int k = 0; k < 4; ++k)
    for (int s = 0; s < 2; ++s)
      for (int c = 0; c < 3; ++c)
        if (!std::isfinite(q.x[k][s][c]))
          throw Error("ccd: non-finite coordinate (point " + std::to_string(k) + ", time " + std::to_string(s) + ")");

  CcdResult result;
  // Per-thread workspace, fully reset for each pair (results do not depend on what it held).
  thread_local Polynomial poly;
  thread_local std::vector<Box> stack;
  poly.reset(q);
  std::int64_t sequence = 0;
  Box children[2];
  int split = -1;

  // Detection, depth first (the set of boxes examined for a miss does not depend on the order).
  stack.clear();
  stack.push_back(Box{{0, 0, 0}, {1, 1, 1}, {0, 0, 0}, sequence++});
  bool found = false;
  while (!stack.empty() && !found) {
    const Box b = stack.back();
    stack.pop_back();
    if (++result.boxes > params.max_boxes) {
      // Give up conservatively: every root left has t >= the smallest t of the boxes left.
      result.hit = result.capped = true;
      set_contact(b, q.kind, result);
      for (const Box& o : stack) result.toi = std::fmin(result.toi, o.lo[0]);
      return result;
    }
    switch (classify(poly, b, params, result, split, 1.0)) {
      case Verdict::Excluded: break;
      case Verdict::Accepted:
        found = true;
        set_contact(b, q.kind, result);
        break;
      case Verdict::Split:
        for (int n = halves(b, split, q.kind, sequence, children); n > 0; --n) stack.push_back(children[n - 1]);
        break;
    }
  }
  if (!found) return result;
  result.hit = true;

  // Earliest contact: refine the boxes that start before the contact found, earliest first,
  // within `toi_boxes`; the time of impact is the smallest start of what is left.
  std::priority_queue<Box, std::vector<Box>, LaterFirst> queue;
  for (const Box& b : stack)
    if (b.lo[0] < result.toi) queue.push(b);
  for (std::int64_t spent = 0; !queue.empty() && queue.top().lo[0] < result.toi; ++spent) {
    if (spent >= params.toi_boxes) {
      result.toi = queue.top().lo[0];
      break;
    }
    const Box b = queue.top();
    queue.pop();
    ++result.boxes;
    switch (classify(poly, b, params, result, split, params.toi_time_bias)) {
      case Verdict::Excluded: break;
      case Verdict::Accepted: set_contact(b, q.kind, result); break;
      case Verdict::Split:
        for (int n = halves(b, split, q.kind, sequence, children); n > 0; --n)
          if (children[n - 1].lo[0] < result.toi) queue.push(children[n - 1]);
        break;
    }
  }
  return result;
}

void put(Pair& q, int k, const Vec3& start, const Vec3& end) {
  for (int c = 0; c < 3; ++c) q.x[k][0][c] = start[c], q.x[k][1][c] = end[c];
}

Vec3 row(const Eigen::MatrixXd& x, int i, const char* what) {
  if (x.cols() != 3) throw Error(std::string("ccd: ") + what + " must have 3 columns");
  if (i < 0 || i >= x.rows())
    throw Error(std::string("ccd: vertex ") + std::to_string(i) + " out of range for " + what + " with " +
                std::to_string(x.rows()) + " rows");
  return x.row(i).transpose();
}

}  // namespace

CcdResult vertex_face_ccd(const Vec3& p0, const Vec3& f00, const Vec3& f10, const Vec3& f20,
                          const Vec3& p1, const Vec3& f01, const Vec3& f11, const Vec3& f21,
                          const CcdParams& params) {
  Pair q{Kind::VertexFace, {}};
  put(q, 0, p0, p1), put(q, 1, f00, f01), put(q, 2, f10, f11), put(q, 3, f20, f21);
  return solve(q, params);
}

CcdResult edge_edge_ccd(const Vec3& a00, const Vec3& a10, const Vec3& b00, const Vec3& b10,
                        const Vec3& a01, const Vec3& a11, const Vec3& b01, const Vec3& b11,
                        const CcdParams& params) {
  Pair q{Kind::EdgeEdge, {}};
  put(q, 0, a00, a01), put(q, 1, a10, a11), put(q, 2, b00, b01), put(q, 3, b10, b11);
  return solve(q, params);
}

CcdResult vertex_face_ccd(const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1, int vertex,
                          const std::array<int, 3>& face, const CcdParams& params) {
  if (x0.rows() != x1.rows()) throw Error("ccd: x0 and x1 have different numbers of rows");
  return vertex_face_ccd(row(x0, vertex, "x0"), row(x0, face[0], "x0"), row(x0, face[1], "x0"),
                         row(x0, face[2], "x0"), row(x1, vertex, "x1"), row(x1, face[0], "x1"),
                         row(x1, face[1], "x1"), row(x1, face[2], "x1"), params);
}

CcdResult edge_edge_ccd(const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1,
                        const std::array<int, 2>& edge_a, const std::array<int, 2>& edge_b,
                        const CcdParams& params) {
  if (x0.rows() != x1.rows()) throw Error("ccd: x0 and x1 have different numbers of rows");
  return edge_edge_ccd(row(x0, edge_a[0], "x0"), row(x0, edge_a[1], "x0"), row(x0, edge_b[0], "x0"),
                       row(x0, edge_b[1], "x0"), row(x1, edge_a[0], "x1"), row(x1, edge_a[1], "x1"),
                       row(x1, edge_b[0], "x1"), row(x1, edge_b[1], "x1"), params);
}

}  // namespace loom::physics::collision
