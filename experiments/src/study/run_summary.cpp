#include "loom/experiments/study/run_summary.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "loom/core/obj_io.hpp"
#include "loom/experiments/study/key_path.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

const std::vector<QualityKey>& quality_keys() {
  static const std::vector<QualityKey> keys = {
      {"quality.metric.min_angle_deg.p5", "metric_min_angle_p5"},
      {"quality.metric.min_angle_deg.min", "metric_min_angle_min"},
      {"quality.metric.min_angle_deg.min_unforced", "metric_min_angle_unforced"},
      {"quality.material.aspect.min", "material_aspect_min"},
      {"quality.world.min_angle_deg.p5", "world_min_angle_p5"},
      {"quality.material.min_angle_deg.p5", "material_min_angle_p5"},
      {"quality.metric.edge_size.share_le_1", "edge_share_le_1"},
      {"quality.metric.edge_size.share_in_sqrt2", "edge_share_in_sqrt2"},
  };
  return keys;
}

std::vector<core::json> read_telemetry(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open telemetry");
  std::vector<core::json> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      out.push_back(core::json::parse(line));
    } catch (const core::json::parse_error& e) {
      throw ParseError(path, n, std::string("invalid JSON record: ") + e.what());
    }
    if (!out.back().is_object()) throw ParseError(path, n, "a telemetry record must be an object");
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

namespace {
double num(const core::json& r, const char* key, double fallback = 0.0) {
  auto it = r.find(key);
  return it != r.end() && it->is_number() ? it->get<double>() : fallback;
}
}  // namespace

core::json summarize_telemetry(const std::vector<core::json>& records) {
  core::json s = core::json::object();
  std::vector<double> faces, verts, wall;
  std::map<std::string, double> phases;
  std::map<std::string, std::vector<double>> quality;
  double relocation_s = 0, relocation_world_max = 0;
  double penetrations = 0, splits = 0, flips = 0, collapses = 0, impacts = 0, rollbacks = 0, bound_hits = 0;
  double penetrations_max = 0, stretch_max = 0, stretch_p99_max = 0, impacts_max = 0, pairs_max = 0;
  bool invariants_ok = true;
  int frames = 0;
  for (const auto& r : records) {
    faces.push_back(num(r, "faces"));
    verts.push_back(num(r, "vertices"));
    int frame = static_cast<int>(num(r, "frame"));
    if (frame > 0) {  // frame 0 is the initial state: no time step behind it
      ++frames;
      wall.push_back(num(r, "wall_s"));
      relocation_s += num(r, "improve_s");
      if (auto p = r.find("phases"); p != r.end() && p->is_object())
        for (auto it = p->begin(); it != p->end(); ++it)
          if (it->is_number()) phases[it.key()] += it->get<double>();
    }
    penetrations += num(r, "penetrations");
    penetrations_max = std::max(penetrations_max, num(r, "penetrations"));
    stretch_max = std::max(stretch_max, num(r, "max_stretch"));
    stretch_p99_max = std::max(stretch_p99_max, num(r, "max_stretch_p99"));
    impacts += num(r, "impacts");
    impacts_max = std::max(impacts_max, num(r, "impacts"));
    pairs_max = std::max(pairs_max, num(r, "proximity_pairs"));
    splits += num(r, "splits");
    rollbacks += num(r, "remesh_rollbacks");
    bound_hits += num(r, "remesh_bound_hits");
    flips += num(r, "flips");
    collapses += num(r, "collapses");
    relocation_world_max = std::max(relocation_world_max, num(r, "relocation_world_max"));
    if (auto it = r.find("invariants_ok"); it != r.end() && it->is_boolean()) invariants_ok &= it->get<bool>();
    for (const auto& q : quality_keys())
      if (const core::json* v = get_by_key_path(r, q.record_path); v && v->is_number())
        quality[q.summary_key].push_back(v->get<double>());
  }
  auto mean = [](const std::vector<double>& v) {
    double t = 0;
    for (double x : v) t += x;
    return v.empty() ? 0.0 : t / v.size();
  };
  double wall_total = 0;
  for (double w : wall) wall_total += w;
  s["frames"] = frames;
  s["wall_s"] = wall_total;
  s["faces_mean"] = mean(faces);
  s["faces_max"] = faces.empty() ? 0.0 : *std::max_element(faces.begin(), faces.end());
  s["vertices_mean"] = mean(verts);
  s["vertices_max"] = verts.empty() ? 0.0 : *std::max_element(verts.begin(), verts.end());
  s["s_per_frame_median"] = median(wall);
  double phase_total = 0;
  for (const auto& [k, v] : phases) phase_total += v;
  core::json shares = core::json::object();
  for (const auto& [k, v] : phases) shares[k] = phase_total > 0 ? v / phase_total : 0.0;
  s["phase_shares"] = shares;
  s["penetrations_total"] = penetrations;
  s["penetrations_max"] = penetrations_max;
  s["max_stretch_max"] = stretch_max;
  s["max_stretch_p99_max"] = stretch_p99_max;
  s["impacts_total"] = impacts;
  s["impacts_max"] = impacts_max;
  s["proximity_pairs_max"] = pairs_max;
  s["invariants_ok"] = invariants_ok;
  s["splits"] = splits;
  s["remesh_rollbacks_total"] = rollbacks;
  s["remesh_bound_hits_total"] = bound_hits;
  s["flips"] = flips;
  s["collapses"] = collapses;
  // Quality: the median over frames and the worst frame (every key is larger-is-better).
  for (const auto& [k, v] : quality) {
    s[k + "_median"] = median(v);
    s[k + "_worst"] = *std::min_element(v.begin(), v.end());
  }
  // The quality passes (remesh.improve): their share of the wall time and the largest world
  // displacement of a relocated vertex.
  s["improve_share"] = wall_total > 0 ? relocation_s / wall_total : 0.0;
  s["relocation_world_max"] = relocation_world_max;
  return s;
}

core::json write_run_summary(const std::string& run_dir, const std::string& failure, const core::json& process,
                             bool interrupted) {
  core::json s = summarize_telemetry(read_telemetry((fs::path(run_dir) / "telemetry.jsonl").string()));
  for (auto it = process.begin(); it != process.end(); ++it) s[it.key()] = it.value();
  s["status"] = !failure.empty() ? "failed" : interrupted ? "interrupted" : "completed";
  s["completed"] = failure.empty() && !interrupted;
  if (!failure.empty()) s["error"] = failure;
  core::write_file_atomic((fs::path(run_dir) / "summary.json").string(), s.dump(2) + "\n");
  return s;
}

bool run_ended(const core::json& summary) {
  const auto it = summary.find("status");
  return it != summary.end() && it->is_string() && (*it == "completed" || *it == "failed");
}

core::json load_run_summary(const std::string& run_dir) {
  fs::path p = fs::path(run_dir) / "summary.json";
  if (fs::exists(p)) return core::read_json_file(p.string());
  return summarize_telemetry(read_telemetry((fs::path(run_dir) / "telemetry.jsonl").string()));
}

}  // namespace loom::experiments
