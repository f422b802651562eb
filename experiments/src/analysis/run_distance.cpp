// Distances between the cloths of two runs, frame by frame.
#include "loom/experiments/analysis/run_distance.hpp"

#include <algorithm>
#include <filesystem>
#include <iterator>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/render/run_dir.hpp"
#include "loom/experiments/sim/run_output.hpp"

namespace loom::experiments::analysis {

namespace fs = std::filesystem;

namespace {

std::string frame_path(const std::string& dir, int frame, int cloth) {
  return (fs::path(dir) / "frames" / RunOutput::frame_name(frame, cloth)).string();
}

// Cloths at a frame: cloth 0, then cloth 1, 2, ... while their files exist.
int cloth_count(const std::string& dir, int frame) {
  int k = 1;
  while (fs::exists(frame_path(dir, frame, k))) ++k;
  return k;
}

}  // namespace

TriangleSurface read_frame_surface(const std::string& obj_path) {
  core::ObjReadOptions opt;
  opt.material = false;  // world positions only
  const core::TriangleSoup soup = core::read_obj_soup(obj_path, opt);
  TriangleSurface s;
  s.name = obj_path;
  s.x.resize(static_cast<Eigen::Index>(soup.x.size()), 3);
  for (std::size_t i = 0; i < soup.x.size(); ++i) s.x.row(static_cast<Eigen::Index>(i)) = soup.x[i].transpose();
  s.faces.resize(static_cast<Eigen::Index>(soup.tris.size()), 3);
  for (std::size_t f = 0; f < soup.tris.size(); ++f)
    for (int k = 0; k < 3; ++k) s.faces(static_cast<Eigen::Index>(f), k) = soup.tris[f][k];
  return s;
}

std::vector<int> shared_frames(const std::string& dir_a, const std::string& dir_b) {
  const std::vector<int> fa = render::list_frames(dir_a), fb = render::list_frames(dir_b);
  std::vector<int> both;
  std::set_intersection(fa.begin(), fa.end(), fb.begin(), fb.end(), std::back_inserter(both));
  if (both.empty())
    throw Error("runs '" + dir_a + "' and '" + dir_b + "' share no frame (frames/NNNNN.obj)");
  return both;
}

std::vector<int> clamp_to_shared(const std::vector<int>& requested, const std::string& dir_a, const std::string& dir_b) {
  const std::vector<int> both = shared_frames(dir_a, dir_b);
  std::vector<int> out;
  for (int f : requested) {
    if (f < 0) throw Error("distance frame " + std::to_string(f) + " is negative");
    out.push_back(std::min(f, both.back()));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

RunDistance run_distance(const std::string& dir_a, const std::string& dir_b, const std::vector<int>& frames,
                         const DistanceParams& params) {
  RunDistance d;
  if (frames.empty()) {
    d.frames = shared_frames(dir_a, dir_b);
  } else {
    d.frames = frames;
    std::sort(d.frames.begin(), d.frames.end());
    d.frames.erase(std::unique(d.frames.begin(), d.frames.end()), d.frames.end());
    for (int f : d.frames) {
      if (f < 0) throw Error("frame " + std::to_string(f) + " is negative");
      for (const std::string& dir : {dir_a, dir_b})
        if (!fs::exists(frame_path(dir, f, 0)))
          throw Error("frame " + std::to_string(f) + " is missing: no file " + frame_path(dir, f, 0));
    }
  }
  for (int f : d.frames) {
    const int ca = cloth_count(dir_a, f), cb = cloth_count(dir_b, f);
    if (ca != cb)
      throw Error("frame " + std::to_string(f) + ": '" + dir_a + "' has " + std::to_string(ca) + " cloth(s), '" +
                  dir_b + "' has " + std::to_string(cb));
    if (d.per_cloth.empty()) {
      d.cloths = ca;
      for (int c = 0; c < ca; ++c) d.per_cloth.push_back({c});
    } else if (ca != d.cloths) {
      throw Error("frame " + std::to_string(f) + " has " + std::to_string(ca) + " cloth(s), frame " +
                  std::to_string(d.frames.front()) + " has " + std::to_string(d.cloths));
    }
    for (int c = 0; c < ca; ++c) {
      FrameDistance row{f, c, surface_distance(read_frame_surface(frame_path(dir_a, f, c)),
                                               read_frame_surface(frame_path(dir_b, f, c)), params)};
      ClothDistanceMax& m = d.per_cloth[c];
      if (m.hausdorff_frame < 0 || row.distance.hausdorff > m.hausdorff_max)
        m.hausdorff_max = row.distance.hausdorff, m.hausdorff_frame = f;
      if (m.mean_frame < 0 || row.distance.mean > m.mean_max) m.mean_max = row.distance.mean, m.mean_frame = f;
      d.hausdorff_max = std::max(d.hausdorff_max, row.distance.hausdorff);
      d.hausdorff_upper_max = std::max(d.hausdorff_upper_max, row.distance.hausdorff_upper);
      d.mean_max = std::max(d.mean_max, row.distance.mean);
      d.capped |= row.distance.a_to_b.capped || row.distance.b_to_a.capped;
      d.rows.push_back(std::move(row));
    }
  }
  return d;
}

core::json to_json(const RunDistance& d) {
  core::json j;
  j["frames"] = d.frames;
  j["cloths"] = d.cloths;
  core::json rows = core::json::array();
  for (const auto& r : d.rows) {
    const SurfaceDistance& s = r.distance;
    rows.push_back({{"frame", r.frame},
                    {"cloth", r.cloth},
                    {"hausdorff", s.hausdorff},
                    {"hausdorff_upper", s.hausdorff_upper},
                    {"hausdorff_a_to_b", s.a_to_b.value},
                    {"hausdorff_b_to_a", s.b_to_a.value},
                    {"face_a", s.a_to_b.face},
                    {"face_b", s.b_to_a.face},
                    {"mean", s.mean},
                    {"mean_a_to_b", s.mean_a_to_b},
                    {"mean_b_to_a", s.mean_b_to_a},
                    {"tolerance", s.a_to_b.tolerance},
                    {"subdivisions", s.a_to_b.subdivisions + s.b_to_a.subdivisions},
                    {"capped", s.a_to_b.capped || s.b_to_a.capped}});
  }
  j["per_frame"] = rows;
  core::json cloths = core::json::array();
  for (const auto& m : d.per_cloth)
    cloths.push_back({{"cloth", m.cloth},
                      {"hausdorff_max", m.hausdorff_max},
                      {"hausdorff_max_frame", m.hausdorff_frame},
                      {"mean_max", m.mean_max},
                      {"mean_max_frame", m.mean_frame}});
  j["per_cloth"] = cloths;
  j["hausdorff_max"] = d.hausdorff_max;
  j["hausdorff_upper_max"] = d.hausdorff_upper_max;
  j["mean_max"] = d.mean_max;
  j["capped"] = d.capped;
  return j;
}

}  // namespace loom::experiments::analysis
