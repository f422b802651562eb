#pragma once
// A study's plots, written to DIR/plots/ as PNG: per scene, faces over simulated time and wall
// time per frame with one series per variant; per run, a histogram of the per-triangle minimum
// angle of its last frame in material and world space (the remesher's quality as the physics
// sees it); over all runs, wall time per frame against vertices (time_vs_vertices.png); per scene with distances
// to a reference (study_distance.hpp), distance against wall time per frame (<scene>_distance_vs_time.png). Runs without telemetry or frames are left out and named in the result.
#include <string>
#include <vector>

#include "loom/experiments/study/study.hpp"

namespace loom::experiments {

struct StudyPlotParams {
  int histogram_bins = 30;        // bins of the minimum-angle histograms
  double histogram_max_deg = 60;  // upper end of their range (0 .. 60°, the equilateral angle)
};

struct StudyPlotsResult {
  std::vector<std::string> written;  // PNG paths
  std::vector<std::string> missing;  // "<run id>: <why>" for runs left out
};

// Per-triangle minimum angles (degrees) of an OBJ frame, in material space (vt) and world space.
// Throws loom::ParseError naming the file for a malformed frame.
struct FrameAngles {
  std::vector<double> material, world;
};
FrameAngles frame_min_angles(const std::string& obj_path);

StudyPlotsResult write_study_plots(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir,
                                   const StudyPlotParams& params = {});

}  // namespace loom::experiments
