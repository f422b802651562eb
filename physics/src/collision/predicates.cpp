// Filtered exact orientation predicates (see predicates.hpp).
#include "loom/physics/collision/predicates.hpp"

#include <cmath>
#include <string>

#include <gmpxx.h>

#include "loom/core/errors.hpp"

namespace loom::physics::collision {
namespace {

constexpr double kUnitRoundoff = 0x1p-53;
// Shewchuk's static bounds are (3 + 16u)u and (7 + 56u)u times the permanent; rounded up here.
constexpr double kOrient2dBound = 4.0 * kUnitRoundoff;
constexpr double kOrient3dBound = 8.0 * kUnitRoundoff;
// Below this permanent a product may have underflowed and the relative bound does not hold.
constexpr double kSmallestPermanent = 1e-250;

// The exact fallback is reached by every non-finite input (its comparisons fail): reject it there.
template <class... V>
void require_finite(const char* what, const V&... points) {
  if (!(points.allFinite() && ...)) throw Error(std::string(what) + ": non-finite coordinate");
}

}  // namespace

int orient2d(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double l = (b.x() - a.x()) * (c.y() - a.y()), r = (b.y() - a.y()) * (c.x() - a.x());
  const double det = l - r, permanent = std::fabs(l) + std::fabs(r);
  if (permanent > kSmallestPermanent && std::isfinite(permanent)) {
    const double bound = kOrient2dBound * permanent;
    if (det > bound) return 1;
    if (det < -bound) return -1;
  }
  require_finite("orient2d", a, b, c);
  const mpq_class ax(a.x()), ay(a.y()), bx(b.x()), by(b.y()), cx(c.x()), cy(c.y());
  return sgn((bx - ax) * (cy - ay) - (by - ay) * (cx - ax));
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
  require_finite("orient3d", a, b, c, d);
  mpq_class q[4][3];
  const Eigen::Vector3d* pts[4] = {&a, &b, &c, &d};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) q[i][k] = (*pts[i])[k];
  mpq_class e[3][3];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) e[i][k] = q[i + 1][k] - q[0][k];
  const mpq_class value = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                          e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                          e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  return sgn(value);
}

}  // namespace loom::physics::collision
