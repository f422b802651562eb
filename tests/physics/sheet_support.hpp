#pragma once
// Small sheets as physics states, without CGAL (core::make_sheet + physics::arrays_from_soup).
#include <random>

#include "loom/core/sheet.hpp"
#include "loom/physics/soup_arrays.hpp"
#include "loom/physics/state.hpp"

namespace loom::test {

// nx x ny cells of a width x height sheet in the plane z = 0 (u = (x, y)).
inline physics::State sheet_state(int nx, int ny, double width = 1.0, double height = 1.0,
                                  physics::Material mat = {}) {
  core::SheetSpec spec;
  spec.width = width, spec.height = height, spec.nx = nx, spec.ny = ny;
  return physics::build_state(physics::arrays_from_soup(core::make_sheet(spec)), mat);
}

// Perturbs every position by up to `amount` in each coordinate.
inline void jiggle(physics::State& s, std::mt19937_64& rng, double amount) {
  std::uniform_real_distribution<double> U(-amount, amount);
  for (int i = 0; i < s.num_vertices(); ++i)
    for (int c = 0; c < 3; ++c) s.x(i, c) += U(rng);
}

// Triangles of an nx x ny grid of (nx+1)(ny+1) vertices numbered row by row, two per cell
// (split along the a-e diagonal), for collision tests that build positions themselves.
inline Eigen::MatrixXi grid_faces(int nx, int ny) {
  Eigen::MatrixXi faces(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, e = c + 1;
      faces.row(f++) << a, b, e;
      faces.row(f++) << a, e, c;
    }
  return faces;
}

inline Eigen::VectorXd flat(const physics::MatX3& x) {
  Eigen::VectorXd out(3 * x.rows());
  for (int i = 0; i < x.rows(); ++i) out.segment<3>(3 * i) = x.row(i).transpose();
  return out;
}
inline void unflat(const Eigen::VectorXd& v, physics::MatX3& x) {
  for (int i = 0; i < x.rows(); ++i) x.row(i) = v.segment<3>(3 * i).transpose();
}

}  // namespace loom::test
