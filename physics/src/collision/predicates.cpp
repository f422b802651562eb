// Filtered exact orientation predicates (see predicates.hpp).
#include "loom/physics/collision/predicates.hpp"

#include <cmath>
#include <string>

#include <gmpxx.h>

#include "loom/core/errors.hpp"
#include "dyadic.hpp"

namespace loom::physics::collision {
namespace {

constexpr double kUnitRoundoff = 0x1p-53;
// Shewchuk's static bounds are (3 + 16u)u and (7 + 56u)u times the permanent; rounded up here.
constexpr double kOrient2dBound = 4.0 * kUnitRoundoff;
constexpr double kOrient3dBound = 8.0 * kUnitRoundoff;
// Below this permanent a product may have underflowed and the relative bound does not hold.
constexpr double kSmallestPermanent = 1e-250;

// The zero-permanent shortcuts below assume gradual underflow (a rounded difference is zero only
// when the coordinates are equal): no flush-to-zero or denormals-are-zero mode, which Loom never
// sets.
// Nonzero coordinate differences at least this large cannot make a product of two (orient2d) or
// three (orient3d) of them underflow to zero: 2^-340 cubed is 2^-1020, above the smallest
// subnormal 2^-1074.
constexpr double kNoUnderflowFactor = 0x1p-340;

// True when every nonzero value is at least kNoUnderflowFactor in magnitude.
template <class... V>
bool no_underflow(const V&... diffs) {
  auto ok = [](const auto& d) {
    for (int k = 0; k < d.size(); ++k)
      if (d[k] != 0 && !(std::fabs(d[k]) >= kNoUnderflowFactor)) return false;
    return true;
  };
  return (ok(diffs) && ...);
}

// The exact fallback is reached by every non-finite input (its comparisons fail): reject it there.
template <class... V>
void require_finite(const char* what, const V&... points) {
  if (!(points.allFinite() && ...)) throw Error(std::string(what) + ": non-finite coordinate");
}

}  // namespace

int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  const double l = u.x() * v.y(), r = u.y() * v.x();
  const double det = l - r, permanent = std::fabs(l) + std::fabs(r);
  if (permanent > kSmallestPermanent && std::isfinite(permanent)) {
    const double bound = kOrient2dBound * permanent;
    if (det > bound) return 1;
    if (det < -bound) return -1;
  }
  // A zero permanent without underflow: each product has a factor that is exactly zero (a
  // rounded difference is zero only when the coordinates are equal), so the exact determinant is
  // zero (collinear points on an axis-aligned line, the common degenerate case).
  if (permanent == 0 && no_underflow(u, v)) return 0;
  require_finite("orient2d", a, b, c);
  const double coords[6] = {a.x(), a.y(), b.x(), b.y(), c.x(), c.y()};
  const int scale = common_scale(coords, 6);
  mpz_class z[6];
  for (int i = 0; i < 6; ++i) scaled_integer(z[i], coords[i], scale);
  return sgn((z[2] - z[0]) * (z[5] - z[1]) - (z[3] - z[1]) * (z[4] - z[0]));
}

int orient3d(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  const Eigen::Vector3d u = b - a, v = c - a, w = d - a;
  const double m1 = v.y() * w.z() - v.z() * w.y(), m2 = v.x() * w.z() - v.z() * w.x(), m3 = v.x() * w.y() - v.y() * w.x();
  const double det = u.x() * m1 - u.y() * m2 + u.z() * m3;
  const double p1 = std::fabs(v.y() * w.z()) + std::fabs(v.z() * w.y());
  const double p2 = std::fabs(v.x() * w.z()) + std::fabs(v.z() * w.x());
  const double p3 = std::fabs(v.x() * w.y()) + std::fabs(v.y() * w.x());
  const double permanent = std::fabs(u.x()) * p1 + std::fabs(u.y()) * p2 + std::fabs(u.z()) * p3;
  if (permanent > kSmallestPermanent && std::isfinite(permanent)) {
    const double bound = kOrient3dBound * permanent;
    if (det > bound) return 1;
    if (det < -bound) return -1;
  }
  // As in orient2d: the exact determinant is zero (coplanar points on an axis-aligned plane).
  if (permanent == 0 && no_underflow(u, v, w)) return 0;
  require_finite("orient3d", a, b, c, d);
  const double coords[12] = {a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), c.x(), c.y(), c.z(), d.x(), d.y(), d.z()};
  const int scale = common_scale(coords, 12);
  mpz_class q[4][3];
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) scaled_integer(q[i][k], coords[3 * i + k], scale);
  mpz_class e[3][3];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) e[i][k] = q[i + 1][k] - q[0][k];
  const mpz_class value = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                          e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                          e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  return sgn(value);
}

}  // namespace loom::physics::collision
