#pragma once
// Locating material points in a cloth given as flat arrays: a uniform grid over material space,
// sqrt(m) x sqrt(m) cells, each listing (in face order) the faces whose u-box overlaps it. Used
// by the separation after remeshing (the pre-remesh cloth at a new vertex's material point) and
// by `loom export --vtk` (the same material point in another frame's mesh). CGAL-free header.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "loom/core/mesh_arrays.hpp"

namespace loom::core {

class MaterialGrid {
 public:
  // Keeps references to u (n x 2) and faces (m x 3): they must outlive the grid.
  MaterialGrid(const MatX2& u, const MatX3i& faces);

  bool empty() const { return cells_.empty(); }
  // The faces listed in the cell containing p (p outside the grid: the nearest cell).
  const std::vector<int>& candidates(const Eigen::Vector2d& p) const;
  // Triangle f's barycentric coordinates of p (sum 1, all >= 0 inside); false for a triangle of
  // zero area in u.
  bool barycentric(int f, const Eigen::Vector2d& p, Eigen::Vector3d& w) const;
  // The face of p's cell with the largest smallest barycentric weight (the containing face when
  // there is one, the first in face order on a shared edge), with its weights; -1 when the cell
  // lists no face of non-zero area.
  int best_in_cell(const Eigen::Vector2d& p, Eigen::Vector3d& w) const;
  // The closest point of triangle f to p as barycentric coordinates, and its squared distance.
  Eigen::Vector3d closest(int f, const Eigen::Vector2d& p, double& dist2) const;

  // The area of one cell (material units squared).
  double cell_area() const { return cell_.x() * cell_.y(); }
  const MatX2& u() const { return u_; }
  const MatX3i& faces() const { return faces_; }

 private:
  std::array<int, 2> cell_of(const Eigen::Vector2d& p) const;
  Eigen::Vector2d corner(int f, int k) const { return u_.row(faces_(f, k)).transpose(); }

  const MatX2& u_;
  const MatX3i& faces_;
  Eigen::Vector2d lo_ = Eigen::Vector2d::Zero(), cell_ = Eigen::Vector2d::Ones();
  std::array<int, 2> dims_{{1, 1}};
  std::vector<std::vector<int>> cells_;
};

}  // namespace loom::core
