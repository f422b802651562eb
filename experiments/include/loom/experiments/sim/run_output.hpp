#pragma once
// The output folder of `loom run`: DIR/config.json (the resolved scene), DIR/frames/NNNNN.obj
// (cloth 0; further cloths NNNNN_clothK.obj; vt = material coordinates / uv_scale),
// DIR/telemetry.jsonl (one FrameTelemetry JSON object per line) and, after a failure,
// DIR/last_good.obj (the last state that stepped without error) and DIR/error.txt.
// CGAL-free header.
#include <fstream>
#include <string>

#include "loom/experiments/sim/simulation.hpp"

namespace loom::experiments {

class RunOutput {
 public:
  // Creates DIR and DIR/frames, writes config.json, truncates telemetry.jsonl. Throws loom::Error
  // when the folder cannot be written.
  RunOutput(const std::string& dir, const Scene& resolved_scene);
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
