// Outward normals of a one-sided obstacle (see obstacle_surface.hpp).
#include "loom/physics/collision/obstacle_surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::physics::collision {

using Eigen::Vector3d;

namespace {
Vector3d row(const core::MatX3& x, int i) { return x.row(i).transpose(); }
std::array<int, 2> sorted(int a, int b) { return a < b ? std::array<int, 2>{a, b} : std::array<int, 2>{b, a}; }
}  // namespace

ObstacleSurface::ObstacleSurface(const core::MatX3i& faces, int vertex_count)
    : faces_(faces), vertex_count_(vertex_count) {
  std::map<std::array<int, 2>, std::array<int, 2>> edges;
  for (int f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = faces(f, k);
      if (v < 0 || v >= vertex_count)
        throw Error("obstacle face " + std::to_string(f) + " names vertex " + std::to_string(v) + " of " +
                    std::to_string(vertex_count));
    }
    if (faces(f, 0) == faces(f, 1) || faces(f, 1) == faces(f, 2) || faces(f, 0) == faces(f, 2))
      throw Error("obstacle face " + std::to_string(f) + " repeats a vertex");
    for (int k = 0; k < 3; ++k) {
      auto it = edges.emplace(sorted(faces(f, k), faces(f, (k + 1) % 3)), std::array<int, 2>{f, -1}).first;
      if (it->second[0] != f) it->second[1] = f;  // a third face overwrites: the check below reports it
    }
  }
  edges_.assign(edges.begin(), edges.end());
  face_normals_.assign(faces.rows(), Vector3d::Zero());
  vertex_normals_.assign(vertex_count, Vector3d::Zero());
}

void ObstacleSurface::update(const core::MatX3& x) {
  if (x.rows() != vertex_count_)
    throw Error("obstacle surface: " + std::to_string(x.rows()) + " positions for " + std::to_string(vertex_count_) +
                " vertices");
  for (int i = 0; i < vertex_count_; ++i)
    if (!x.row(i).allFinite()) throw Error("obstacle vertex " + std::to_string(i) + " is not finite");
  std::fill(vertex_normals_.begin(), vertex_normals_.end(), Vector3d::Zero());
  for (int f = 0; f < faces_.rows(); ++f) {
    const Vector3d p[3] = {row(x, faces_(f, 0)), row(x, faces_(f, 1)), row(x, faces_(f, 2))};
    const Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]);
    face_normals_[f] = n.norm() > 0 ? Vector3d(n.normalized()) : Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {  // angle weights: a fine fan around a vertex does not dominate
      const Vector3d e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      vertex_normals_[faces_(f, k)] += angle * face_normals_[f];
    }
  }
  for (Vector3d& n : vertex_normals_)
    if (n.norm() > 0) n.normalize();
}

Vector3d ObstacleSurface::edge_normal(int a, int b) const {
  const std::array<int, 2> key = sorted(a, b);
  auto it = std::lower_bound(edges_.begin(), edges_.end(), key,
                             [](const auto& e, const std::array<int, 2>& k) { return e.first < k; });
  if (it == edges_.end() || it->first != key) return Vector3d::Zero();
  Vector3d n = face_normals_[it->second[0]];
  if (it->second[1] >= 0) n += face_normals_[it->second[1]];
  return n.norm() > 0 ? Vector3d(n.normalized()) : Vector3d::Zero();
}

std::string obstacle_orientation_problem(const core::MatX3& x, const core::MatX3i& faces) {
  std::map<std::array<int, 2>, int> directed;  // directed edge -> uses
  std::map<std::array<int, 2>, int> undirected;
  for (int f = 0; f < faces.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces(f, k), b = faces(f, (k + 1) % 3);
      if (++directed[{a, b}] > 1)
        return "faces are not consistently oriented: edge (" + std::to_string(a) + ", " + std::to_string(b) +
               ") runs the same way in two faces (face " + std::to_string(f) + ")";
      if (++undirected[sorted(a, b)] > 2)
        return "edge (" + std::to_string(a) + ", " + std::to_string(b) + ") has more than two faces (face " +
               std::to_string(f) + ")";
    }
  bool closed = true;
  for (const auto& [e, uses] : undirected) closed &= uses == 2;
  if (!closed) return "";
  double volume = 0;  // Σ a · (b x c) / 6
  for (int f = 0; f < faces.rows(); ++f)
    volume += row(x, faces(f, 0)).dot(row(x, faces(f, 1)).cross(row(x, faces(f, 2)))) / 6.0;
  if (!(volume > 0)) {
    return "the closed mesh encloses a volume of " + num(volume) +
           " m^3: its faces point inward (obstacles must face outward, towards the cloth)";
  }
  return "";
}

}  // namespace loom::physics::collision
