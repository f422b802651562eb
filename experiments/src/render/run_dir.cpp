#include "loom/experiments/render/run_dir.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/params_io.hpp"

namespace fs = std::filesystem;

namespace loom::experiments::render {

namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string frame_name(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05d", frame);
  return buf;
}

// Parses "obstacle_K_NNNNN" into (K, frame).
bool parse_obstacle_stem(const std::string& stem, int& k, int& frame) {
  const std::string prefix = "obstacle_";
  if (stem.rfind(prefix, 0) != 0) return false;
  const std::string rest = stem.substr(prefix.size());
  const auto us = rest.find('_');
  if (us == std::string::npos) return false;
  const std::string ks = rest.substr(0, us), fs_ = rest.substr(us + 1);
  if (!all_digits(ks) || !all_digits(fs_) || ks.size() > 6 || fs_.size() > 9) return false;
  k = std::stoi(ks);
  frame = std::stoi(fs_);
  return true;
}

fs::path frames_dir(const std::string& run_dir) { return fs::path(run_dir) / "frames"; }

}  // namespace

RunIndex index_run(const std::string& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw Error("run directory '" + run_dir + "' does not exist");
  const fs::path fd = frames_dir(run_dir);
  if (!fs::is_directory(fd, ec)) throw Error("run directory '" + run_dir + "' has no frames/ folder");
  RunIndex index;
  index.dir = run_dir;
  std::map<int, std::map<int, std::string>> obstacles;  // frame -> K -> path: sorted, not directory order
  for (const auto& e : fs::directory_iterator(fd, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".obj") continue;
    const std::string stem = e.path().stem().string();
    int k = 0, f = 0;
    if (all_digits(stem) && stem.size() <= 9)
      index.frames.push_back(std::stoi(stem));
    else if (parse_obstacle_stem(stem, k, f))
      obstacles[f][k] = e.path().string();
  }
  if (ec) throw Error("cannot list " + fd.string() + ": " + ec.message());
  if (index.frames.empty()) throw Error("run directory '" + run_dir + "' has no cloth frames (frames/NNNNN.obj)");
  std::sort(index.frames.begin(), index.frames.end());
  for (const auto& [f, by_k] : obstacles)
    for (const auto& [k, path] : by_k) index.obstacles[f].push_back(path);
  return index;
}

std::vector<int> list_frames(const std::string& run_dir) { return index_run(run_dir).frames; }

std::string cloth_frame_path(const std::string& run_dir, int frame) {
  return (frames_dir(run_dir) / (frame_name(frame) + ".obj")).string();
}

std::vector<std::string> cloth_frame_paths(const std::string& run_dir, int frame) {
  std::vector<std::string> out = {cloth_frame_path(run_dir, frame)};
  for (int k = 1;; ++k) {
    const fs::path p = frames_dir(run_dir) / (frame_name(frame) + "_cloth" + std::to_string(k) + ".obj");
    if (!fs::exists(p)) break;
    out.push_back(p.string());
  }
  return out;
}

std::vector<std::string> obstacle_frame_paths(const RunIndex& index, int frame) {
  auto it = index.obstacles.find(frame);
  return it == index.obstacles.end() ? std::vector<std::string>{} : it->second;
}

FrameGeometry load_frame(const RunIndex& index, int frame) {
  FrameGeometry g;
  g.frame = frame;
  const std::string cloth = cloth_frame_path(index.dir, frame);
  if (!fs::exists(cloth)) throw Error("frame " + std::to_string(frame) + " does not exist (" + cloth + ")");
  g.cloth = core::read_obj_soup(cloth);  // without vt only a flat cloth has material coordinates
  const std::vector<std::string> paths = cloth_frame_paths(index.dir, frame);
  for (std::size_t k = 1; k < paths.size(); ++k) {  // further cloths, appended
    const core::TriangleSoup more = core::read_obj_soup(paths[k]);
    const int o = static_cast<int>(g.cloth.x.size());
    g.cloth.x.insert(g.cloth.x.end(), more.x.begin(), more.x.end());
    g.cloth.u.insert(g.cloth.u.end(), more.u.begin(), more.u.end());
    for (auto t : more.tris) g.cloth.tris.push_back({t[0] + o, t[1] + o, t[2] + o});
    // source lines stay one per element (0: not from the first file's lines)
    if (g.cloth.tri_line.size() == static_cast<std::size_t>(g.cloth.tris.size() - more.tris.size()))
      g.cloth.tri_line.resize(g.cloth.tris.size(), 0);
    if (g.cloth.x_line.size() == static_cast<std::size_t>(o)) g.cloth.x_line.resize(g.cloth.x.size(), 0);
    g.cloth.node.clear();  // drawn, not sewn: the cloths' world nodes do not carry over
  }
  // Obstacles need no material coordinates: accept any shape when deriving the unused u.
  core::ObjReadOptions obstacle_opt;
  obstacle_opt.ignore_vt = true;
  obstacle_opt.flat_tolerance = std::numeric_limits<double>::infinity();
  for (const auto& path : obstacle_frame_paths(index, frame)) g.obstacles.push_back(core::read_obj_soup(path, obstacle_opt));
  return g;
}

Bounds scan_obj_bounds(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open file");
  Bounds b;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.size() < 2 || line[0] != 'v' || !std::isspace(static_cast<unsigned char>(line[1]))) continue;
    Eigen::Vector3d p;
    const char* c = line.c_str() + 1;
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i) {
      char* end = nullptr;
      p[i] = std::strtod(c, &end);
      ok = end != c;
      c = end;
    }
    if (!ok || !p.allFinite()) throw ParseError(path, n, "malformed vertex: expected 'v x y z' with finite numbers");
    b.add(p);
  }
  return b;
}

Bounds run_bounds(const RunIndex& index, bool cloth_only) {
  Bounds b;
  for (int f : index.frames) {
    for (const auto& p : cloth_frame_paths(index.dir, f)) b.add(scan_obj_bounds(p));
    if (cloth_only) continue;
    for (const auto& p : obstacle_frame_paths(index, f)) b.add(scan_obj_bounds(p));
  }
  return b;
}

std::vector<int> spread_frames(const std::vector<int>& all, int count) {
  if (count <= 0 || all.empty()) return {};
  if (static_cast<int>(all.size()) <= count) return all;
  std::vector<int> out;
  for (int i = 0; i < count; ++i) {
    const std::size_t idx = count == 1 ? all.size() - 1
                                       : static_cast<std::size_t>(std::lround(double(i) * (all.size() - 1) / (count - 1)));
    if (out.empty() || out.back() != all[idx]) out.push_back(all[idx]);
  }
  return out;
}

RunHints read_run_hints(const std::string& run_dir) {
  RunHints h;
  const fs::path cfg = fs::path(run_dir) / "config.json";
  std::error_code ec;
  if (!fs::exists(cfg, ec)) return h;
  std::ifstream in(cfg);
  core::json j;
  try {
    j = core::json::parse(in);
  } catch (const std::exception& e) {
    throw ParseError(cfg.string(), 0, std::string("not valid JSON: ") + e.what());
  }
  // Either a scene at the top level or wrapped as {"scene": ...}.
  const core::json& scene = j.contains("scene") && j["scene"].is_object() ? j["scene"] : j;
  if (scene.contains("gravity") && scene["gravity"].is_array() && scene["gravity"].size() == 3) {
    Eigen::Vector3d g;
    bool ok = true;
    for (int i = 0; i < 3; ++i) ok = ok && scene["gravity"][i].is_number(), g[i] = ok ? scene["gravity"][i].get<double>() : 0;
    if (ok && g.allFinite()) h.gravity = g;
  }
  if (scene.contains("cloths") && scene["cloths"].is_array() && !scene["cloths"].empty()) {
    const core::json& c = scene["cloths"][0];
    if (c.contains("remesh") && c["remesh"].contains("sizing")) {
      const core::json& s = c["remesh"]["sizing"];
      if (s.contains("size_min") && s["size_min"].is_number()) h.size_min = s["size_min"].get<double>();
      if (s.contains("size_max") && s["size_max"].is_number()) h.size_max = s["size_max"].get<double>();
    }
  }
  return h;
}

}  // namespace loom::experiments::render
