// Frames, telemetry and the resolved configuration of a run.
#include "loom/experiments/sim/run_output.hpp"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/obj_io.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {

// What `loom run` writes into DIR (and `loom render` adds): only these are ever removed.
bool is_run_output(const fs::path& entry) {
  const std::string name = entry.filename().string();
  for (const char* known : {"config.json", "telemetry.jsonl", "frames", "summary.json", "error.txt",
                            "checkpoint.bin", "render", "vtk"})
    if (name == known) return true;
  return name.rfind("last_good", 0) == 0 || (entry.extension() == ".tmp" && is_run_output(entry.stem()));
}

// The run outputs in DIR, described for a message ("" when there are none).
std::string run_outputs(const fs::path& dir) {
  std::size_t entries = 0, frames = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += is_run_output(e.path());
  if (entries == 0) return "";
  if (fs::is_directory(dir / "frames"))
    for (const auto& e : fs::directory_iterator(dir / "frames"))
      if (e.path().extension() == ".obj" && e.path().filename().string().rfind("obstacle_", 0) != 0) ++frames;
  return "a run with " + std::to_string(frames) + " cloth frame files";
}

// Removes the run outputs of DIR; any other file stays.
void clear_run(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!is_run_output(e.path())) continue;
    fs::remove_all(e.path(), ec);
    if (ec) throw Error("cannot clear " + e.path().string() + ": " + ec.message());
  }
}

// The frame number of a frame file: NNNNN.obj, NNNNN_clothK.obj, obstacle_K_NNNNN.obj (the
// group of at least five digits); -1 for any other name.
long frame_of(const std::string& name) {
  for (std::size_t i = 0; i < name.size();) {
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) { ++i; continue; }
    std::size_t j = i;
    while (j < name.size() && std::isdigit(static_cast<unsigned char>(name[j]))) ++j;
    if (j - i >= 5) return std::stol(name.substr(i, j - i));
    i = j;
  }
  return -1;
}

}  // namespace

std::string RunOutput::checkpoint_path(const std::string& dir) { return (fs::path(dir) / "checkpoint.bin").string(); }

std::string prepare_run_dir(const std::string& dir_name, RunDirPolicy policy) {
  const fs::path dir(dir_name);
  if (fs::exists(dir) && !fs::is_directory(dir)) throw Error("--out " + dir_name + ": exists and is not a folder");
  if (!fs::exists(dir)) return "";
  const std::string held = run_outputs(dir);
  if (held.empty()) return "";
  if (policy == RunDirPolicy::resume && fs::exists(RunOutput::checkpoint_path(dir_name)))
    return RunOutput::checkpoint_path(dir_name);
  if (policy == RunDirPolicy::fresh)
    throw Error("--out " + dir_name + " already holds " + held +
                ": give --overwrite to clear it and start again, or --resume to continue that run");
  clear_run(dir);  // --overwrite, or --resume of a run that never wrote a checkpoint
  return "";
}

RunOutput::RunOutput(const std::string& dir, const Scene& scene, int resume_frame) : dir_(dir) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "frames", ec);
  if (ec) throw Error("cannot create output folder " + dir + ": " + ec.message());
  core::json config = scene_to_json(scene);
  if (!scene.import_notes.is_null()) config["imported_from"] = scene.import_notes;
  core::write_file_atomic((fs::path(dir) / "config.json").string(), config.dump(2) + "\n");
  const fs::path tel = fs::path(dir) / "telemetry.jsonl";
  if (resume_frame >= 0) {
    // Keep the telemetry of frames up to the checkpoint; a line cut short by a kill is dropped.
    std::ifstream in(tel);
    std::string line, kept;
    while (std::getline(in, line)) {
      core::json j = core::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("frame") || !j["frame"].is_number_integer()) continue;
      if (j["frame"].get<long>() <= resume_frame) kept += line + "\n";
    }
    in.close();
    core::write_file_atomic(tel.string(), kept);
    for (const char* stale : {"summary.json", "error.txt"}) fs::remove(fs::path(dir) / stale, ec);
    for (const fs::path& folder : {fs::path(dir), fs::path(dir) / "frames", fs::path(dir) / "vtk"})
      for (const auto& e : fs::directory_iterator(folder, ec)) {  // vtk/ (ParaView files) may be absent
        const std::string name = e.path().filename().string();
        const bool later_frame = folder != fs::path(dir) && frame_of(name) > resume_frame;
        const bool leftover = name.rfind("last_good", 0) == 0 || e.path().extension() == ".tmp";
        if (e.is_regular_file() && (later_frame || leftover)) fs::remove(e.path(), ec);
      }
    telemetry_.open(tel, std::ios::app);
  } else {
    telemetry_.open(tel, std::ios::trunc);
  }
  if (!telemetry_) throw Error("cannot write " + tel.string());
}

void RunOutput::write_checkpoint(Simulation& sim, const std::string& context) {
  std::ostringstream os;
  sim.write_checkpoint(os, context);
  core::write_file_atomic(checkpoint_path(dir_), os.str());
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
    if (s.face_u.rows() > 0)  // seams: one vt per face corner
      core::write_obj(s.x, s.face_u, s.faces, (fs::path(dir_) / name).string(), sim.scene().cloths[c].uv_scale);
    else
      core::write_obj(s.x, s.u, s.faces, (fs::path(dir_) / name).string(), sim.scene().cloths[c].uv_scale);
  }
  core::write_file_atomic((fs::path(dir_) / "error.txt").string(),
                          message + "\n(last good state: time " + num(sim.time()) + " s, step " +
                              std::to_string(sim.steps()) + ")\n");
}

}  // namespace loom::experiments
