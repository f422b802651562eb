// The ParaView files of a run: per-object PolyData frames and their collections.
#include "loom/experiments/export/vtk_series.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "loom/core/errors.hpp"
#include "loom/core/params_io.hpp"
#include "loom/experiments/export/face_fields.hpp"
#include "loom/experiments/render/triangle_colour.hpp"
#include "loom/experiments/sim/obstacles.hpp"

namespace loom::experiments::vtk {

namespace fs = std::filesystem;

namespace {
DataArray vectors(const std::string& name, const core::MatX3& v) {
  return {name, 3, std::vector<double>(v.data(), v.data() + v.size())};
}
}  // namespace

std::vector<ObstacleFrame> obstacle_frames(const Obstacles& obstacles, double t, double t_prev, double frame_time) {
  std::vector<ObstacleFrame> out;
  for (int k = 0; k < obstacles.size(); ++k) {
    ObstacleFrame o;
    o.x = obstacles.positions(k, t);
    o.faces = obstacles.triangles(k);
    o.velocity = t_prev < t ? obstacles.velocities(k, t_prev, t) : obstacles.velocities(k, t, t + frame_time);
    out.push_back(std::move(o));
  }
  return out;
}

PolyData cloth_polydata(const ClothFrame& c, double time) {
  PolyData d;
  d.time = time;
  d.points = c.x;
  d.triangles = c.faces;
  const long m = c.faces.rows();
  const bool sizing = !c.face_sizing.empty();
  if (sizing && static_cast<long>(c.face_sizing.size()) != m)
    throw Error("VTK cloth frame: " + std::to_string(c.face_sizing.size()) + " sizing tensors for " +
                std::to_string(m) + " faces");
  DataArray size{"material_size", 1, {}}, aniso{"material_anisotropy", 1, {}}, smax{"stretch_max", 1, {}},
      smin{"stretch_min", 1, {}}, amat{"min_angle_material_deg", 1, {}}, aworld{"min_angle_world_deg", 1, {}},
      lmin{"sizing_length_min", 1, {}}, lmax{"sizing_length_max", 1, {}}, saniso{"sizing_anisotropy", 1, {}};
  for (long f = 0; f < m; ++f) {
    const int i = c.faces(f, 0), j = c.faces(f, 1), k = c.faces(f, 2);
    const Eigen::Vector2d u0 = c.u.row(i).transpose(), u1 = c.u.row(j).transpose(), u2 = c.u.row(k).transpose();
    const Eigen::Vector3d x0 = c.x.row(i).transpose(), x1 = c.x.row(j).transpose(), x2 = c.x.row(k).transpose();
    size.values.push_back(render::material_triangle_size(u0, u1, u2));
    aniso.values.push_back(render::material_triangle_anisotropy(u0, u1, u2));
    const Stretches s = principal_stretches(x0, x1, x2, u0, u1, u2);
    smax.values.push_back(s.max);
    smin.values.push_back(s.min);
    amat.values.push_back(min_angle_deg(u0, u1, u2));
    aworld.values.push_back(min_angle_deg(x0, x1, x2));
    if (sizing) {
      const SizingMeasures sm = sizing_measures(c.face_sizing[f]);
      lmin.values.push_back(sm.length_min);
      lmax.values.push_back(sm.length_max);
      saniso.values.push_back(sm.anisotropy);
    }
  }
  d.cell_data = {size, aniso, smax, smin, amat, aworld};
  if (sizing) d.cell_data.insert(d.cell_data.end(), {lmin, lmax, saniso});
  d.point_data.push_back(vectors(c.velocity_name, c.velocity));
  d.point_data.push_back({"material_coordinates", 2, std::vector<double>(c.u.data(), c.u.data() + c.u.size())});
  return d;
}

PolyData obstacle_polydata(const ObstacleFrame& o, double time) {
  PolyData d;
  d.time = time;
  d.points = o.x;
  d.triangles = o.faces;
  d.point_data.push_back(vectors("velocity_frame_average", o.velocity));
  return d;
}

std::map<int, double> read_frame_times(const std::string& run_dir) {
  std::map<int, double> times;
  std::ifstream in(fs::path(run_dir) / "telemetry.jsonl");
  for (std::string line; std::getline(in, line);) {
    const core::json j = core::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("frame") || !j["frame"].is_number_integer() ||
        !j.contains("time") || !j["time"].is_number())
      continue;
    times[j["frame"].get<int>()] = j["time"].get<double>();
  }
  return times;
}

bool has_series(const std::string& run_dir) { return fs::is_directory(fs::path(run_dir) / "vtk"); }

VtkSeries::VtkSeries(const std::string& vtk_dir, int cloths, int obstacles) : dir_(vtk_dir) {
  std::error_code ec;
  fs::create_directories(vtk_dir, ec);
  if (ec) throw Error("cannot create the ParaView folder " + vtk_dir + ": " + ec.message());
  for (int c = 0; c < cloths; ++c) objects_.push_back("cloth" + std::to_string(c));
  for (int k = 0; k < obstacles; ++k) objects_.push_back("obstacle" + std::to_string(k));
  entries_.assign(objects_.size(), {});
}

std::string VtkSeries::file_name(const std::string& object, int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%05d.vtp", frame);
  return object + buf;
}

void VtkSeries::restore(const std::map<int, double>& times, int last_frame) {
  for (std::size_t o = 0; o < objects_.size(); ++o) {
    entries_[o].clear();
    for (const auto& [frame, time] : times) {
      if (frame > last_frame) break;
      const std::string name = file_name(objects_[o], frame);
      if (fs::exists(fs::path(dir_) / name)) entries_[o].push_back({time, name});
    }
  }
  write_collections();
}

void VtkSeries::write_frame(int frame, double time, const std::vector<ClothFrame>& cloths,
                            const std::vector<ObstacleFrame>& obstacles) {
  if (cloths.size() + obstacles.size() != objects_.size())
    throw Error("VTK frame " + std::to_string(frame) + ": " + std::to_string(cloths.size()) + " cloths and " +
                std::to_string(obstacles.size()) + " obstacles for a series of " + std::to_string(objects_.size()) +
                " objects");
  for (std::size_t o = 0; o < objects_.size(); ++o) {
    const std::string name = file_name(objects_[o], frame);
    write_vtp((fs::path(dir_) / name).string(), o < cloths.size() ? cloth_polydata(cloths[o], time)
                                                                 : obstacle_polydata(obstacles[o - cloths.size()], time));
    auto& list = entries_[o];
    while (!list.empty() && list.back().file >= name) list.pop_back();  // a frame written again replaces itself
    list.push_back({time, name});
  }
  write_collections();
}

void VtkSeries::write_collections() const {
  for (std::size_t o = 0; o < objects_.size(); ++o)
    write_pvd((fs::path(dir_) / (objects_[o] + ".pvd")).string(), entries_[o]);
}

}  // namespace loom::experiments::vtk
