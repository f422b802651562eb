// Frames, telemetry and the resolved configuration of a run.
#include "loom/experiments/sim/run_output.hpp"

#include <cstdio>
#include <filesystem>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

RunOutput::RunOutput(const std::string& dir, const Scene& scene) : dir_(dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "frames", ec);
  if (ec) throw Error("cannot create output folder " + dir + ": " + ec.message());
  core::json config = scene_to_json(scene);
  if (!scene.import_notes.is_null()) config["imported_from"] = scene.import_notes;
  core::write_file_atomic((fs::path(dir) / "config.json").string(), config.dump(2) + "\n");
  telemetry_.open(fs::path(dir) / "telemetry.jsonl", std::ios::trunc);
  if (!telemetry_) throw Error("cannot write " + (fs::path(dir) / "telemetry.jsonl").string());
}

std::string RunOutput::frame_name(int frame, int cloth) {
  char buf[64];
  if (cloth == 0)
    std::snprintf(buf, sizeof buf, "%05d.obj", frame);
  else
    std::snprintf(buf, sizeof buf, "%05d_cloth%d.obj", frame, cloth);
  return buf;
}

void RunOutput::write_meshes(const Simulation& sim, int frame) {
  for (int c = 0; c < sim.num_cloths(); ++c)
    core::write_obj(sim.mesh(c), (fs::path(dir_) / "frames" / frame_name(frame, c)).string(),
                    sim.scene().cloths[c].uv_scale);
}

void RunOutput::write_telemetry(const FrameTelemetry& tel) {
  telemetry_ << tel.to_json().dump() << "\n";
  telemetry_.flush();
}

void RunOutput::write_frame(const Simulation& sim, const FrameTelemetry& tel) {
  write_meshes(sim, tel.frame);
  write_telemetry(tel);
}

void RunOutput::write_failure(const Simulation& sim, const std::string& message) {
  // From the physics states, which hold the last good step (Simulation restores them on every
  // failure); the meshes may be half way through a remesh.
  for (int c = 0; c < sim.num_cloths(); ++c) {
    const std::string name = c == 0 ? "last_good.obj" : "last_good_cloth" + std::to_string(c) + ".obj";
    const physics::State& s = sim.state(c);
    core::write_obj(s.x, s.u, s.faces, (fs::path(dir_) / name).string(), sim.scene().cloths[c].uv_scale);
  }
  core::write_file_atomic((fs::path(dir_) / "error.txt").string(),
                          message + "\n(last good state: time " + std::to_string(sim.time()) + " s, step " +
                              std::to_string(sim.steps()) + ")\n");
}

}  // namespace loom::experiments
