#pragma once
// The ParaView output of a run, DIR/vtk/ (`loom run --vtk`, `loom export --vtk`):
//   clothC_NNNNN.vtp, obstacleK_NNNNN.vtp   one PolyData file per object and frame
//   clothC.pvd, obstacleK.pvd               one collection per object: its files and frame times
// Cloth files carry, per face (CellData): material_size (sqrt(2A) of the material triangle, m, as
// `loom render` colours it), material_anisotropy (σ1/σ2 of the map from the unit equilateral
// triangle to the material triangle: the anisotropy of the metric the triangle realises),
// stretch_max and stretch_min (singular values of the deformation gradient world/material),
// min_angle_material_deg and min_angle_world_deg, and, from `loom run` on an adaptively remeshed
// cloth only, sizing_length_min, sizing_length_max (m) and sizing_anisotropy of the face's sizing
// tensor; per vertex (PointData): material_coordinates (m, 2 components) and either velocity
// (`loom run`: the simulation's velocity at the frame, m/s) or velocity_frame_average (`loom
// export`: see material_locator.hpp). Obstacle files carry velocity_frame_average per vertex: the
// motion's displacement over the previous frame (frame 0: over the next frame_time) divided by it.
// CGAL-free header.
#include <map>
#include <string>
#include <vector>

#include "loom/core/mesh_arrays.hpp"
#include "loom/experiments/export/vtk_writer.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::experiments {
class Obstacles;
}

namespace loom::experiments::vtk {

struct ClothFrame {
  core::MatX3 x;        // n x 3 world positions (m)
  core::MatX2 u;        // n x 2 material coordinates (m)
  core::MatX3i faces;   // m x 3
  core::MatX3 velocity; // n x 3 (m/s)
  std::string velocity_name = "velocity";
  std::vector<Eigen::Matrix2d> face_sizing;  // m tensors (m^-2), or empty: no sizing fields
};

// A cloth frame straight from the simulation's mesh (vertex and face order as write_obj's),
// with the mesh's velocities and, when `with_sizing`, its face sizing tensors.
ClothFrame cloth_frame(const core::ClothMesh& mesh, bool with_sizing);

struct ObstacleFrame {
  core::MatX3 x;
  core::MatX3i faces;
  core::MatX3 velocity;
};
// Every obstacle at time t; velocities over [t_prev, t] (t_prev < t), else over [t, t + frame_time].
std::vector<ObstacleFrame> obstacle_frames(const Obstacles& obstacles, double t, double t_prev, double frame_time);

PolyData cloth_polydata(const ClothFrame& frame, double time);
PolyData obstacle_polydata(const ObstacleFrame& frame, double time);

// The times of a run's frames from DIR/telemetry.jsonl (frame -> time, s); a line cut short by a
// kill is skipped. Empty when there is no telemetry.
std::map<int, double> read_frame_times(const std::string& run_dir);
// Whether RUN_DIR holds ParaView files (a vtk/ folder).
bool has_series(const std::string& run_dir);

class VtkSeries {
 public:
  // Files go to `vtk_dir` (created). Throws loom::Error when it cannot be created.
  VtkSeries(const std::string& vtk_dir, int cloths, int obstacles);
  // Continuing a run from frame `last_frame`: the collections list the files of frames up to it
  // that exist, at the times given, and are rewritten now (later frames' files are gone already).
  void restore(const std::map<int, double>& times, int last_frame);
  // Writes the frame's files, then rewrites every collection.
  void write_frame(int frame, double time, const std::vector<ClothFrame>& cloths,
                   const std::vector<ObstacleFrame>& obstacles);
  static std::string file_name(const std::string& object, int frame);
  const std::string& dir() const { return dir_; }

 private:
  void write_collections() const;
  std::string dir_;
  std::vector<std::string> objects_;  // "cloth0", ..., "obstacle0", ...
  std::vector<std::vector<CollectionEntry>> entries_;
};

}  // namespace loom::experiments::vtk
