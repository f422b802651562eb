// Exact triangle-triangle intersection (see triangle_intersection.hpp).
#include "loom/physics/collision/triangle_intersection.hpp"

#include <algorithm>

#include "loom/core/parallel.hpp"
#include "loom/physics/collision/predicates.hpp"

namespace loom::physics::collision {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Drops coordinate k.
Vector2d drop(const Vector3d& x, int k) { return k == 0 ? Vector2d(x.y(), x.z()) : k == 1 ? Vector2d(x.x(), x.z()) : Vector2d(x.x(), x.y()); }

// x on the closed segment [c, d], given that the three are collinear.
bool on_collinear_segment(const Vector2d& c, const Vector2d& d, const Vector2d& x) {
  return std::min(c.x(), d.x()) <= x.x() && x.x() <= std::max(c.x(), d.x()) && std::min(c.y(), d.y()) <= x.y() &&
         x.y() <= std::max(c.y(), d.y());
}

bool segments_intersect_2d(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  const int d1 = orient2d(c, d, a), d2 = orient2d(c, d, b), d3 = orient2d(a, b, c), d4 = orient2d(a, b, d);
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  if (d1 == 0 && on_collinear_segment(c, d, a)) return true;
  if (d2 == 0 && on_collinear_segment(c, d, b)) return true;
  if (d3 == 0 && on_collinear_segment(a, b, c)) return true;
  if (d4 == 0 && on_collinear_segment(a, b, d)) return true;
  return false;
}

// Closed segment against closed triangle in the plane.
bool segment_intersects_triangle_2d(const Vector2d& a, const Vector2d& b, const Vector2d& p, const Vector2d& q,
                                    const Vector2d& r) {
  if (orient2d(p, q, r) != 0) {  // a proper triangle: an endpoint inside, or an edge crossed
    for (const Vector2d* x : {&a, &b}) {
      const int s1 = orient2d(p, q, *x), s2 = orient2d(q, r, *x), s3 = orient2d(r, p, *x);
      if ((s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)) return true;
    }
  }
  // (A degenerate triangle is the union of its edges.)
  return segments_intersect_2d(a, b, p, q) || segments_intersect_2d(a, b, q, r) || segments_intersect_2d(a, b, r, p);
}

// The triangle's normal is exactly zero iff all three coordinate projections are degenerate.
bool degenerate(const Vector3d& p, const Vector3d& q, const Vector3d& r) {
  for (int k = 0; k < 3; ++k)
    if (orient2d(drop(p, k), drop(q, k), drop(r, k)) != 0) return false;
  return true;
}

}  // namespace

bool segments_intersect(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  if (orient3d(a, b, c, d) != 0) return false;
  // Coplanar: some coordinate projection is one-to-one on a common plane (or line), and a
  // projection never separates meeting segments, so they meet iff all three projections meet.
  for (int k = 0; k < 3; ++k)
    if (!segments_intersect_2d(drop(a, k), drop(b, k), drop(c, k), drop(d, k))) return false;
  return true;
}

bool segment_intersects_triangle(const Vector3d& a, const Vector3d& b, const Vector3d& p, const Vector3d& q,
                                 const Vector3d& r) {
  if (degenerate(p, q, r)) return segments_intersect(a, b, p, q) || segments_intersect(a, b, q, r) || segments_intersect(a, b, r, p);
  const int oa = orient3d(p, q, r, a), ob = orient3d(p, q, r, b);
  if (oa * ob > 0) return false;  // strictly on one side
  if (oa == 0 && ob == 0) {
    // Coplanar: the projection dropping a coordinate of a nonzero normal component is
    // one-to-one on the plane; the others cannot separate, so require all three.
    for (int k = 0; k < 3; ++k)
      if (!segment_intersects_triangle_2d(drop(a, k), drop(b, k), drop(p, k), drop(q, k), drop(r, k))) return false;
    return true;
  }
  // The segment meets the plane in one point; it is in the closed triangle iff the line (a, b)
  // passes on the same side of (or through) the three edges.
  const int s1 = orient3d(a, b, p, q), s2 = orient3d(a, b, q, r), s3 = orient3d(a, b, r, p);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

bool triangles_intersect(const std::array<Vector3d, 3>& s, const std::array<Vector3d, 3>& t) {
  for (int k = 0; k < 3; ++k) {
    if (segment_intersects_triangle(s[k], s[(k + 1) % 3], t[0], t[1], t[2])) return true;
    if (segment_intersects_triangle(t[k], t[(k + 1) % 3], s[0], s[1], s[2])) return true;
  }
  return false;
}

namespace {

std::array<Vector3d, 3> triangle(const SweptMesh& m, const Eigen::MatrixXd& x, int f) {
  return {x.row(m.faces()(f, 0)).transpose(), x.row(m.faces()(f, 1)).transpose(), x.row(m.faces()(f, 2)).transpose()};
}

// Candidate face pairs per chunk of the parallel exact tests.
constexpr std::size_t kFacePairChunk = 256;

// The candidates (f, g) for which intersect(f, g) holds, tested in parallel, in candidate order.
template <class Test>
std::vector<std::array<int, 2>> intersecting(const std::vector<std::array<int, 2>>& candidates, Test&& intersect) {
  return core::parallel_collect<std::array<int, 2>>(
      candidates.size(),
      [&](std::size_t k, std::vector<std::array<int, 2>>& out) {
        if (intersect(candidates[k][0], candidates[k][1])) out.push_back(candidates[k]);
      },
      kFacePairChunk);
}

}  // namespace

std::vector<std::array<int, 2>> intersecting_face_pairs(SweptMesh& a, const Eigen::MatrixXd& xa, SweptMesh& b,
                                                        const Eigen::MatrixXd& xb) {
  a.update(xa, xa, 0.0);
  b.update(xb, xb, 0.0);
  const std::vector<std::array<int, 2>> candidates = face_pairs(a, b);
  return intersecting(candidates, [&](int f, int g) { return triangles_intersect(triangle(a, xa, f), triangle(b, xb, g)); });
}

std::vector<std::array<int, 2>> self_intersecting_face_pairs(SweptMesh& mesh, const Eigen::MatrixXd& x) {
  mesh.update(x, x, 0.0);
  const std::vector<std::array<int, 2>> candidates = self_face_pairs(mesh);
  return intersecting(candidates, [&](int f, int g) { return triangles_intersect(triangle(mesh, x, f), triangle(mesh, x, g)); });
}

}  // namespace loom::physics::collision
