#pragma once
// The output folder of `loom run`: DIR/config.json (the resolved scene), DIR/frames/NNNNN.obj
// (cloth 0; further cloths NNNNN_clothK.obj; vt = material coordinates / uv_scale),
// DIR/telemetry.jsonl (one FrameTelemetry JSON object per line) and, after a failure,
// DIR/last_good.obj (the last state that stepped without error) and DIR/error.txt;
// DIR/checkpoint.bin, the exact state after the last checkpointed frame (`--resume`); with
// `loom run --vtk`, DIR/vtk/ (ParaView files, export/vtk_series.hpp).
// CGAL-free header.
#include <fstream>
#include <string>

#include "loom/experiments/sim/simulation.hpp"

namespace loom::experiments {

// What `loom run` may do with an output folder that already holds a run's outputs (config.json,
// telemetry.jsonl, frames/, summary.json, error.txt, checkpoint.bin, render/, vtk/, last_good*.obj).
// Other files in the folder (a scene, a log) are never touched.
enum class RunDirPolicy {
  fresh,      // refuse a folder that holds run outputs
  overwrite,  // remove the run outputs, then start at frame 0
  resume,     // continue from DIR/checkpoint.bin when there is one, else as overwrite
};

// Applies the policy to DIR before a run. Returns the path of the checkpoint to resume from, or
// "" to start at frame 0. Throws loom::Error naming DIR and what it holds when the policy refuses.
std::string prepare_run_dir(const std::string& dir, RunDirPolicy policy);

class RunOutput {
 public:
  // Creates DIR and DIR/frames, writes config.json, truncates telemetry.jsonl. With
  // `resume_frame` >= 0 (continuing a run from its checkpoint of that frame) it instead keeps the
  // telemetry of frames 0..resume_frame and removes every later frame file (frames/, vtk/), summary.json,
  // error.txt, last_good*.obj and temporary files, then appends. Throws loom::Error when the
  // folder cannot be written.
  RunOutput(const std::string& dir, const Scene& resolved_scene, int resume_frame = -1);
  // DIR/checkpoint.bin, written atomically after a frame's files (Simulation::write_checkpoint).
  void write_checkpoint(Simulation& sim, const std::string& context);
  static std::string checkpoint_path(const std::string& dir);
  // The cloth files of a frame (DIR/frames/NNNNN.obj), then its telemetry line; write_frame does both.
  void write_meshes(const Simulation& sim, int frame);
  void write_telemetry(const FrameTelemetry& telemetry);
  void write_frame(const Simulation& sim, const FrameTelemetry& telemetry);
  // DIR/last_good.obj (further cloths last_good_clothK.obj) from the simulation's states and
  // DIR/error.txt with the message and the last good time and step.
  void write_failure(const Simulation& sim, const std::string& message);
  const std::string& dir() const { return dir_; }
  static std::string frame_name(int frame, int cloth);

 private:
  std::string dir_;
  std::ofstream telemetry_;
};

}  // namespace loom::experiments
