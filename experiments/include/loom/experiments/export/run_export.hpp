#pragma once
// `loom export RUN_DIR --vtk`: the ParaView files of an existing run (vtk_series.hpp), from
// RUN_DIR/config.json (the resolved scene: cloth count, uv_scale, obstacles and their motion),
// RUN_DIR/telemetry.jsonl (which frames there are, and their times) and the cloth frames
// RUN_DIR/frames/NNNNN.obj (NNNNN_clothK.obj). Frames hold no velocities: each vertex gets
// velocity_frame_average, from the previous frame (frame 0: the next one) through
// material_locator.hpp. Obstacles are placed by the scene's motion at each frame's time.
// CGAL-free header.
#include <string>

namespace loom::experiments::vtk {

struct ExportReport {
  int frames = 0, cloths = 0, obstacles = 0;
  std::string vtk_dir;
};

// Writes into `vtk_dir` ("" = RUN_DIR/vtk). A folder that already holds .vtp/.pvd files is
// refused unless `overwrite` (which removes those files, nothing else). Throws loom::Error when
// RUN_DIR is not a run (no config.json or frames/), a frame file the telemetry lists is missing,
// or a frame file is malformed (ParseError: file and line).
ExportReport export_run_vtk(const std::string& run_dir, const std::string& vtk_dir, bool overwrite);

}  // namespace loom::experiments::vtk
