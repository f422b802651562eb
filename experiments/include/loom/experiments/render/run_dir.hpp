#pragma once
// Reading a run directory for rendering: DIR/frames/NNNNN.obj (cloth), DIR/frames/
// obstacle_K_NNNNN.obj (obstacle K), DIR/config.json (sizing bounds and gravity, when present).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "loom/experiments/render/camera.hpp"
#include "loom/experiments/render/frame_renderer.hpp"

namespace loom::experiments::render {

// Frame numbers with a cloth file, ascending. Throws loom::Error when the folder or its
// frames/ subfolder is missing or holds no cloth frame.
std::vector<int> list_frames(const std::string& run_dir);

std::string cloth_frame_path(const std::string& run_dir, int frame);
// Obstacle files of the frame, ordered by obstacle index K.
std::vector<std::string> obstacle_frame_paths(const std::string& run_dir, int frame);

// Reads the cloth (with vt, required) and the obstacles of a frame with core::read_obj_soup.
// Throws loom::ParseError / loom::Error naming the file for a malformed or missing frame.
FrameGeometry load_frame(const std::string& run_dir, int frame);

// Bounds of the `v` lines of an OBJ file (a light scan used to frame a whole sequence).
// Throws loom::ParseError for an unreadable file or a malformed vertex line.
Bounds scan_obj_bounds(const std::string& path);
// Bounds over the cloth and obstacles of all the given frames.
Bounds run_bounds(const std::string& run_dir, const std::vector<int>& frames);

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
