#pragma once
// Rendering a run directory: chosen frames to DIR/render/NNNNN.png and a montage of them to
// DIR/render/montage.png, all framed on the bounds over every frame of the run and coloured
// on one size scale (config.json's size_min..size_max when present, else the frames' range).
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "loom/experiments/render/frame_renderer.hpp"

namespace loom::experiments::render {

struct RenderRunOptions {
  std::vector<int> frames;      // empty: `spread_count` frames spread over the run
  int spread_count = 6;
  RenderParams params;          // size, view, wireframe... of each frame image
  bool view_given = false;      // params.camera.view set by the user (else the default view)
  int tile_width = 0;           // montage tile size; 0: half the frame size
  int tile_height = 0;
  bool montage = true;
  // Camera framing: on everything, on the cloth alone, or (Auto) on everything unless the whole
  // scene's bounding-box diagonal exceeds `auto_fit_ratio` x the cloth's (large floors), then
  // on the cloth.
  enum class Fit { All, Cloth, Auto };
  Fit fit = Fit::Auto;
  double auto_fit_ratio = 4.0;
  std::optional<std::pair<double, double>> size_range;  // colour scale override, m
  // Called with (0, total) once the frames are chosen, then after each image (frames, then the
  // montage tiles) with (done, total); may be empty.
  std::function<void(int, int)> on_image;
};

struct RenderRunResult {
  std::vector<int> frames;
  std::vector<std::string> images;  // one per frame
  std::string montage;              // "" when not written
  ColourScale colours;              // the scale used
};

// Throws loom::Error (missing folder, no frames, a requested frame that does not exist) or
// loom::ParseError (a malformed frame file, with file and line) before writing anything wrong.
RenderRunResult render_run(const std::string& run_dir, const RenderRunOptions& opt);

}  // namespace loom::experiments::render
