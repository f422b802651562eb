// Building the flat-array state and its rest data (METHOD.md §1, §4).
#include "loom/physics/state.hpp"

#include <cmath>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/physics/energies/bending.hpp"
#include "loom/physics/energies/stretching.hpp"
#include "loom/physics/materials/data_material.hpp"

namespace loom::physics {

namespace {
void check_finite_rows(const MatX3& a, const char* what) {
  for (int i = 0; i < a.rows(); ++i)
    if (!a.row(i).allFinite())
      throw MeshError(std::string("physics state: ") + what + " of vertex " + std::to_string(i) +
                      " is not finite");
}

bending::Vec12 hinge_coords(const MatX3& x, const Eigen::Vector4i& h) {
  bending::Vec12 c;
  for (int k = 0; k < 4; ++k) c.segment<3>(3 * k) = x.row(h[k]).transpose();
  return c;
}
}  // namespace

void rebuild_rest_data(State& s, bool rest_angles_from_world) {
  const int n = s.num_vertices(), m = s.num_faces(), h = s.num_hinges();
  s.Dm_inv.resize(m, 4);
  s.rest_area.resize(m);
  s.mass = Eigen::VectorXd::Zero(n);
  const double density = effective_density(s.material);  // a data material's table density (ARCSIM_FORMAT.md §8.9)
  for (int f = 0; f < m; ++f) {
    Eigen::Vector3i t = s.faces.row(f).transpose();
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= n)
        throw MeshError("physics state: face " + std::to_string(f) + " names vertex " +
                        std::to_string(t[k]) + " but there are " + std::to_string(n));
    Eigen::Matrix2d beta;
    double area = 0;
    if (!stretching::rest_data(corner_u(s, f, 0), corner_u(s, f, 1), corner_u(s, f, 2), beta, area))
      throw MeshError("physics state: face " + std::to_string(f) +
                      " has a non-positive material area (inverted or degenerate rest triangle)");
    s.Dm_inv.row(f) << beta(0, 0), beta(0, 1), beta(1, 0), beta(1, 1);
    s.rest_area[f] = area;
    for (int k = 0; k < 3; ++k) s.mass[t[k]] += density * area / 3.0;  // METHOD.md §1
  }
  s.hinge_weight.resize(h);
  s.hinge_rest_angle = Eigen::VectorXd::Zero(h);
  // Face areas per hinge: find the two faces through their opposite vertices.
  for (int i = 0; i < h; ++i) {
    Eigen::Vector4i hv = s.hinges.row(i).transpose();
    for (int k = 0; k < 4; ++k)
      if (hv[k] < 0 || hv[k] >= n)
        throw MeshError("physics state: hinge " + std::to_string(i) + " names vertex " +
                        std::to_string(hv[k]) + " but there are " + std::to_string(n));
    if (s.face_u.rows() > 0) {
      // With seams the two faces may lie in different panels: the edge's material length is
      // the first face's (the panels' lengths of a sewn edge may differ), the areas their own.
      if (s.hinge_faces.rows() != h)
        throw MeshError("physics state: " + std::to_string(s.hinge_faces.rows()) + " hinge faces for " +
                        std::to_string(h) + " hinges");
      const int f1 = s.hinge_faces(i, 0), f2 = s.hinge_faces(i, 1);
      if (f1 < 0 || f1 >= m || f2 < 0 || f2 >= m)
        throw MeshError("physics state: hinge " + std::to_string(i) + " names a face out of range");
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      bool found = false;
      for (int k = 0; k < 3; ++k)  // the corner of f1 at hv[0] to the one at hv[1]
        if (s.faces(f1, k) == hv[0] && s.faces(f1, (k + 1) % 3) == hv[1]) {
          e = corner_u(s, f1, (k + 1) % 3) - corner_u(s, f1, k);
          found = true;
        }
      if (!found)
        throw MeshError("physics state: hinge " + std::to_string(i) + " is not an edge of its face " + std::to_string(f1));
      s.hinge_weight[i] = e.squaredNorm() / (2.0 * (s.rest_area[f1] + s.rest_area[f2]));
    } else {
      Eigen::Vector2d e = s.u.row(hv[1]) - s.u.row(hv[0]);
      auto tri_area = [&](int a, int b, int c) {
        Eigen::Vector2d p = s.u.row(b) - s.u.row(a), q = s.u.row(c) - s.u.row(a);
        return 0.5 * std::abs(p.x() * q.y() - p.y() * q.x());
      };
      double A1 = tri_area(hv[0], hv[1], hv[2]), A2 = tri_area(hv[1], hv[0], hv[3]);
      s.hinge_weight[i] = e.squaredNorm() / (2.0 * (A1 + A2));  // METHOD.md §4, |e|²/(2(A1+A2))
    }
    if (rest_angles_from_world) s.hinge_rest_angle[i] = bending::dihedral_angle(hinge_coords(s.x, hv));
  }
  ++s.topology_version;
}

State build_state(const core::MeshArrays& a, const Material& material, bool rest_angles_from_world) {
  State s;
  const int n = a.num_vertices();
  if (a.x0.rows() != n || a.v.rows() != n || a.u.rows() != n ||
      static_cast<int>(a.pinned.size()) != n)
    throw MeshError("physics state: mesh arrays disagree on the vertex count (" + std::to_string(n) + ")");
  check_finite_rows(a.x, "position");
  check_finite_rows(a.x0, "start-of-step position");
  check_finite_rows(a.v, "velocity");
  s.x = a.x;
  s.x0 = a.x0;
  s.v = a.v;
  s.u = a.u;
  s.pinned = a.pinned;
  s.faces = a.faces;
  s.hinges = a.hinges;
  s.index = a.index;
  if (a.face_u.rows() > 0) {
    if (a.face_u.rows() != a.faces.rows() || a.hinge_faces.rows() != a.hinges.rows())
      throw MeshError("physics state: mesh arrays disagree on the face or hinge count of the seams");
    s.face_u = a.face_u;
    s.hinge_faces = a.hinge_faces;
  }
  s.material = material;
  rebuild_rest_data(s, rest_angles_from_world);
  return s;
}

void copy_to_arrays(const State& s, core::MeshArrays& a) {
  if (a.num_vertices() != s.num_vertices())
    throw Error("copy_to_arrays: state has " + std::to_string(s.num_vertices()) +
                " vertices, arrays have " + std::to_string(a.num_vertices()));
  a.x = s.x;
  a.x0 = s.x0;
  a.v = s.v;
}

double kinetic_energy(const State& s) {
  double ke = 0;
  for (int i = 0; i < s.num_vertices(); ++i) ke += 0.5 * s.mass[i] * s.v.row(i).squaredNorm();
  return ke;
}

Eigen::Vector3d momentum(const State& s) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < s.num_vertices(); ++i) p += s.mass[i] * s.v.row(i).transpose();
  return p;
}

}  // namespace loom::physics
