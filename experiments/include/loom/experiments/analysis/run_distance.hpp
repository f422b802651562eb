#pragma once
// Distances between the cloths of two run folders (DIR/frames/NNNNN.obj for cloth 0,
// NNNNN_clothK.obj for cloth K), frame by frame: symmetric Hausdorff and mean distance
// (surface_distance.hpp) per frame and cloth, and their maxima over the frames. CGAL-free header.
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/experiments/analysis/surface_distance.hpp"

namespace loom::experiments::analysis {

struct FrameDistance {
  int frame = 0;
  int cloth = 0;
  SurfaceDistance distance;  // A = the first run's cloth, B = the second's
};

struct ClothDistanceMax {
  int cloth = 0;
  double hausdorff_max = 0;
  int hausdorff_frame = -1;  // the frame of hausdorff_max
  double mean_max = 0;
  int mean_frame = -1;
};

struct RunDistance {
  std::vector<int> frames;          // the frames compared, ascending
  int cloths = 0;                   // cloths per frame
  std::vector<FrameDistance> rows;  // frame by frame, cloth by cloth
  std::vector<ClothDistanceMax> per_cloth;
  double hausdorff_max = 0, mean_max = 0;  // over every frame and cloth
  double hausdorff_upper_max = 0;          // max of the certified upper bounds
  bool capped = false;                     // some Hausdorff search reached its subdivision cap
};

// A frame file as a surface (world positions and faces; material coordinates are not read).
// Throws loom::ParseError naming the file.
TriangleSurface read_frame_surface(const std::string& obj_path);

// Frames that hold a cloth file in both runs, ascending. Throws loom::Error naming the folder
// when one has no frames.
std::vector<int> shared_frames(const std::string& dir_a, const std::string& dir_b);

// Requested frames for a study: each clamped to the last frame both runs hold (a frame past a
// run's end means its last frame), duplicates removed, ascending.
std::vector<int> clamp_to_shared(const std::vector<int>& requested, const std::string& dir_a, const std::string& dir_b);

// The distances at `frames` (empty: every shared frame). Throws loom::Error naming the file for
// a listed frame missing in either run, a negative frame, different cloth counts at a frame, and
// the errors of check_surface / read_frame_surface naming the frame file.
RunDistance run_distance(const std::string& dir_a, const std::string& dir_b, const std::vector<int>& frames,
                         const DistanceParams& params = {});

// {"frames": [...], "cloths": n, "per_frame": [{frame, cloth, hausdorff, hausdorff_upper,
// hausdorff_a_to_b, hausdorff_b_to_a, face_a, face_b, mean, mean_a_to_b, mean_b_to_a, tolerance,
// subdivisions, capped}],
// "per_cloth": [...], "hausdorff_max", "hausdorff_upper_max", "mean_max", "capped"}.
core::json to_json(const RunDistance& d);

}  // namespace loom::experiments::analysis
