#pragma once
// Rigid obstacles of a scene as flat arrays: triangle meshes read from OBJ, placed by their
// transform, moved by their keyframed motion. Collision code sees only positions at a time
// (n x 3), triangles (m x 3) and per-vertex velocities. CGAL-free header.
#include <string>
#include <vector>

#include "loom/core/mesh_arrays.hpp"
#include "loom/experiments/scene.hpp"

namespace loom::experiments {

class Obstacles {
 public:
  // Loads every obstacle's mesh. Throws ParseError (file:line) or ConfigError (key path).
  explicit Obstacles(const Scene& scene);

  int size() const { return static_cast<int>(placed_.size()); }
  // World positions of obstacle k at time t (s): its motion's pose applied to the placed mesh.
  core::MatX3 positions(int k, double t) const;
  // Vertex velocities of obstacle k averaged over [t0, t1] (the linear trajectory CCD assumes).
  core::MatX3 velocities(int k, double t0, double t1) const;
  const core::MatX3i& triangles(int k) const { return tris_[k]; }
  bool moving(int k) const { return !motions_[k].keyframes.empty(); }

  // Writes DIR/frames/obstacle_K_NNNNN.obj for every obstacle at time t.
  void write_frame(const std::string& run_dir, int frame, double t) const;
  static std::string frame_name(int k, int frame);

 private:
  std::vector<core::MatX3> placed_;  // after the scene transform, before the motion
  std::vector<core::MatX3i> tris_;
  std::vector<Motion> motions_;
};

}  // namespace loom::experiments
