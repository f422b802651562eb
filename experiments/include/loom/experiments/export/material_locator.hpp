#pragma once
// Locating material points in a cloth frame (`loom export --vtk`): frames store no velocities,
// and remeshing changes the vertices between frames, so a vertex's frame-averaged velocity is
// its world position minus the world position of the same material point in the other frame's
// mesh (found in material space), over the time between the frames. CGAL-free header.
#include <Eigen/Core>
#include <vector>

#include "loom/core/material_grid.hpp"
#include "loom/core/mesh_arrays.hpp"

namespace loom::experiments::vtk {

// A cloth frame as flat arrays: world positions, material coordinates, triangles.
struct FrameMesh {
  core::MatX3 x;
  core::MatX2 u;
  core::MatX3i faces;
};

// The world position of material points in a frame (core::MaterialGrid over its u).
class MaterialLocator {
 public:
  explicit MaterialLocator(const FrameMesh& mesh);
  // The world position of material point p: interpolated linearly in the triangle holding p or,
  // for a point outside every triangle (a boundary point a rounding error off), at the closest
  // point of the closest triangle.
  Eigen::Vector3d world_position(const Eigen::Vector2d& p) const;

 private:
  Eigen::Vector3d interpolate(int f, const Eigen::Vector3d& b) const;

  const FrameMesh& mesh_;
  core::MaterialGrid grid_;
};

// (current.x - other(current.u)) / (t_current - t_other): backward when `other` is the previous
// frame, forward (the sign still right) when it is the next one. n x 3, m/s.
core::MatX3 frame_average_velocity(const FrameMesh& current, double t_current, const FrameMesh& other,
                                   double t_other);

}  // namespace loom::experiments::vtk
