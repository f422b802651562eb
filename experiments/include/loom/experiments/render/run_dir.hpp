#pragma once
// Reading a run directory for rendering: DIR/frames/NNNNN.obj (cloth), DIR/frames/
// obstacle_K_NNNNN.obj (obstacle K), DIR/config.json (sizing bounds and gravity, when present).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "loom/experiments/render/camera.hpp"
#include "loom/experiments/render/frame_renderer.hpp"

namespace loom::experiments::render {

// Frame numbers with a cloth file, ascending. Throws loom::Error when the folder or its
// frames/ subfolder is missing or holds no cloth frame.
std::vector<int> list_frames(const std::string& run_dir);

// Every frame file of a run, from one scan of DIR/frames (cheap for long runs).
struct RunIndex {
  std::string dir;
  std::vector<int> frames;                               // cloth frames, ascending
  std::map<int, std::vector<std::string>> obstacles;     // frame -> obstacle files ordered by K
};
// Same errors as list_frames.
RunIndex index_run(const std::string& run_dir);

std::string cloth_frame_path(const std::string& run_dir, int frame);
// Every cloth file of the frame: cloth 0 (cloth_frame_path), then NNNNN_clothK.obj for
// K = 1, 2, ... while they exist (a scene with several cloths).
std::vector<std::string> cloth_frame_paths(const std::string& run_dir, int frame);
// Obstacle files of the frame, ordered by obstacle index K.
std::vector<std::string> obstacle_frame_paths(const RunIndex& index, int frame);

// Reads the cloth and the obstacles of a frame with core::read_obj_soup. The cloth's material
// coordinates come from vt (or its plane when it has no vt and is flat). Several cloths are
// drawn as one: their soups are concatenated in cloth order.
// Throws loom::ParseError / loom::Error naming the file for a malformed or missing frame.
FrameGeometry load_frame(const RunIndex& index, int frame);

// Bounds of the `v` lines of an OBJ file (a light scan used to frame a whole sequence).
// Throws loom::ParseError for an unreadable file or a malformed vertex line.
Bounds scan_obj_bounds(const std::string& path);
// Bounds over the cloth (and, unless `cloth_only`, the obstacles) of every frame of the run.
Bounds run_bounds(const RunIndex& index, bool cloth_only = false);

// `count` frames spread evenly over `all` (first and last included); all of them when fewer.
std::vector<int> spread_frames(const std::vector<int>& all, int count);

// What config.json tells the renderer, when it is present and says it.
struct RunHints {
  std::optional<double> size_min, size_max;  // remesh.sizing of the first cloth, m
  std::optional<Eigen::Vector3d> gravity;    // m/s^2
};
// Throws loom::ParseError when config.json exists but is not valid JSON.
RunHints read_run_hints(const std::string& run_dir);

}  // namespace loom::experiments::render
