// ParaView files of an existing run.
#include "loom/experiments/export/run_export.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/params_io.hpp"
#include "loom/experiments/export/material_locator.hpp"
#include "loom/experiments/export/vtk_series.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/obstacles.hpp"
#include "loom/experiments/sim/run_output.hpp"

namespace loom::experiments::vtk {

namespace fs = std::filesystem;

namespace {

using Frame = std::vector<FrameMesh>;  // one per cloth

Frame load_frame(const fs::path& frames_dir, int frame, const Scene& scene) {
  Frame out;
  for (std::size_t c = 0; c < scene.cloths.size(); ++c) {
    const fs::path path = frames_dir / RunOutput::frame_name(frame, static_cast<int>(c));
    if (!fs::exists(path)) throw Error(path.string() + ": missing frame file (cloth " + std::to_string(c) + ", frame " +
                                       std::to_string(frame) + ")");
    core::ObjReadOptions opt;
    opt.uv_scale = scene.cloths[c].uv_scale;
    const core::TriangleSoup soup = core::read_obj_soup(path.string(), opt);
    if (soup.tris.empty()) throw ParseError(path.string(), 0, "a cloth frame without triangles");
    if (soup.u.size() != soup.x.size())
      throw ParseError(path.string(), 0, "no material coordinates (vt lines): not a frame written by loom run");
    FrameMesh m;
    m.x.resize(static_cast<int>(soup.x.size()), 3);
    m.u.resize(static_cast<int>(soup.u.size()), 2);
    m.faces.resize(static_cast<int>(soup.tris.size()), 3);
    for (int i = 0; i < m.x.rows(); ++i) m.x.row(i) = soup.x[i].transpose(), m.u.row(i) = soup.u[i].transpose();
    for (int f = 0; f < m.faces.rows(); ++f) m.faces.row(f) << soup.tris[f][0], soup.tris[f][1], soup.tris[f][2];
    out.push_back(std::move(m));
  }
  return out;
}

// Cloth-0 frame numbers found in frames/ (NNNNN.obj), ascending.
std::vector<int> listed_frames(const fs::path& frames_dir) {
  std::vector<int> frames;
  for (const auto& e : fs::directory_iterator(frames_dir)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".obj" || stem.empty() || stem.size() > 9 ||
        !std::all_of(stem.begin(), stem.end(), [](unsigned char ch) { return std::isdigit(ch); }))
      continue;
    frames.push_back(std::stoi(stem));
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

bool is_paraview_file(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".vtp" || ext == ".pvd" || (ext == ".tmp" && is_paraview_file(p.stem()));
}

}  // namespace

ExportReport export_run_vtk(const std::string& run_dir, const std::string& vtk_dir_arg, bool overwrite) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw Error(run_dir + ": no such run folder");
  const fs::path config = dir / "config.json", frames_dir = dir / "frames";
  if (!fs::is_regular_file(config))
    throw Error(run_dir + " is not a run folder: it has no config.json (the resolved scene loom run writes)");
  if (!fs::is_directory(frames_dir)) throw Error(run_dir + " is not a run folder: it has no frames/ folder");
  core::json j = core::read_json_file(config.string());
  if (j.is_object()) j.erase("imported_from");  // loom run's note, not a scene key
  const Scene scene = scene_from_json(j, config.string(), dir.string());
  if (scene.cloths.empty()) throw Error(config.string() + ": the scene has no cloth");

  // The frames: those the telemetry lists (each must have its files), else those in frames/.
  const std::map<int, double> telemetry = read_frame_times(run_dir);
  std::vector<std::pair<int, double>> frames(telemetry.begin(), telemetry.end());
  if (frames.empty())
    for (int f : listed_frames(frames_dir)) frames.emplace_back(f, f * scene.frame_time);
  if (frames.empty()) throw Error(run_dir + " holds no cloth frames (frames/NNNNN.obj)");
  // Every file is there before anything is written.
  for (const auto& [frame, time] : frames)
    for (std::size_t c = 0; c < scene.cloths.size(); ++c) {
      const fs::path path = frames_dir / RunOutput::frame_name(frame, static_cast<int>(c));
      if (!fs::exists(path))
        throw Error(path.string() + ": missing frame file (cloth " + std::to_string(c) + ", frame " +
                    std::to_string(frame) + (telemetry.empty() ? "" : ", listed in telemetry.jsonl") + ")");
    }

  const std::string vtk_dir = vtk_dir_arg.empty() ? (dir / "vtk").string() : vtk_dir_arg;
  if (fs::exists(vtk_dir) && !fs::is_directory(vtk_dir)) throw Error(vtk_dir + ": exists and is not a folder");
  if (fs::is_directory(vtk_dir)) {
    std::vector<fs::path> held;
    for (const auto& e : fs::directory_iterator(vtk_dir))
      if (e.is_regular_file() && is_paraview_file(e.path())) held.push_back(e.path());
    if (!held.empty() && !overwrite)
      throw Error(vtk_dir + " already holds " + std::to_string(held.size()) +
                  " ParaView files (.vtp, .pvd): give --overwrite to replace them");
    std::error_code ec;
    for (const fs::path& p : held)
      if (!fs::remove(p, ec) && ec) throw Error("cannot remove " + p.string() + ": " + ec.message());
  }

  const Obstacles obstacles(scene);
  VtkSeries series(vtk_dir, static_cast<int>(scene.cloths.size()), obstacles.size());
  Frame previous, current = load_frame(frames_dir, frames[0].first, scene);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto [frame, time] = frames[i];
    std::optional<Frame> next;
    if (i + 1 < frames.size()) next = load_frame(frames_dir, frames[i + 1].first, scene);
    std::vector<ClothFrame> cloths;
    for (std::size_t c = 0; c < current.size(); ++c) {
      ClothFrame cf;
      cf.x = current[c].x;
      cf.u = current[c].u;
      cf.faces = current[c].faces;
      cf.velocity_name = "velocity_frame_average";
      if (i > 0)
        cf.velocity = frame_average_velocity(current[c], time, previous[c], frames[i - 1].second);
      else if (next)
        cf.velocity = frame_average_velocity(current[c], time, (*next)[c], frames[i + 1].second);
      else
        cf.velocity = core::MatX3::Zero(cf.x.rows(), 3);
      cloths.push_back(std::move(cf));
    }
    const double t_prev = i > 0 ? frames[i - 1].second : time;
    series.write_frame(frame, time, cloths, obstacle_frames(obstacles, time, t_prev, scene.frame_time));
    if (next) previous = std::move(current), current = std::move(*next);
  }
  return {static_cast<int>(frames.size()), static_cast<int>(scene.cloths.size()), obstacles.size(), vtk_dir};
}

}  // namespace loom::experiments::vtk
