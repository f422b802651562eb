// Distances of a study's runs to their reference variant: summary columns and distance.json.
#include "loom/experiments/study/study_distance.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/analysis/run_distance.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/experiments/study/study.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

void assign_distance_references(const DistanceSpec& spec, const std::string& scene_stem, std::vector<StudyRun>& runs,
                                std::size_t first) {
  if (spec.reference.empty()) return;
  std::map<std::string, const StudyRun*> refs;  // repeat suffix -> the reference's run
  std::string names;
  for (std::size_t i = first; i < runs.size(); ++i) {
    const StudyRun& r = runs[i];
    if (r.base_variant == spec.reference) refs.emplace(r.variant.substr(r.base_variant.size()), &r);
    if (names.find("'" + r.base_variant + "'") == std::string::npos)
      names += (names.empty() ? "'" : ", '") + r.base_variant + "'";
  }
  if (refs.empty())
    throw ConfigError("distance.reference", "no variant named '" + spec.reference + "' for scene " + scene_stem +
                                                " (variants: " + names + ")");
  for (std::size_t i = first; i < runs.size(); ++i) {
    StudyRun& r = runs[i];
    if (r.base_variant == spec.reference) continue;
    auto it = refs.find(r.variant.substr(r.base_variant.size()));
    r.distance_reference = (it == refs.end() ? refs.begin()->second : it->second)->id;
    r.distance_frames = spec.frames;
  }
}

namespace {

std::string number_cell(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

// The reference's median time per frame over the run's (summary.json); "" when either is missing.
std::string speedup_cell(const std::string& run_dir, const std::string& reference_dir) {
  core::json a, b;
  try {
    a = load_run_summary(run_dir), b = load_run_summary(reference_dir);
  } catch (const Error&) {
    return "";  // no summary and no readable telemetry: no time to compare
  }
  const char* key = "s_per_frame_median";
  if (!a.contains(key) || !b.contains(key) || !a[key].is_number() || !b[key].is_number()) return "";
  const double ta = a[key].get<double>(), tb = b[key].get<double>();
  return ta > 0 && tb > 0 ? number_cell(tb / ta) : "";
}

}  // namespace

StudyDistanceTable study_distance_table(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir) {
  StudyDistanceTable t;
  std::vector<int> requested;
  bool any = false;
  std::map<std::string, const StudyRunStatus*> by_id;
  for (const auto& st : statuses) {
    by_id[st.run.id] = &st;
    if (st.run.distance_reference.empty()) continue;
    any = true;
    for (int f : st.run.distance_frames)
      if (std::find(requested.begin(), requested.end(), f) == requested.end()) requested.push_back(f);
  }
  if (!any) return t;
  std::sort(requested.begin(), requested.end());
  t.headers = {"speedup", "hausdorff_max", "mean_distance_max"};
  for (int f : requested) t.headers.push_back("hausdorff_f" + std::to_string(f));
  const fs::path runs_dir = fs::path(out_dir) / "runs";
  auto finished = [](const StudyRunStatus& s) { return s.exit_code == 0 && s.state.empty(); };
  for (const auto& st : statuses) {
    std::vector<std::string>& row = t.cells.emplace_back(t.headers.size());
    const std::string& ref = st.run.distance_reference;
    if (ref.empty()) continue;
    const auto it = by_id.find(ref);
    if (it == by_id.end() || !finished(*it->second)) {
      t.notes.push_back(st.run.id + ": reference run " + ref + " did not finish");
      continue;
    }
    if (!finished(st)) {
      t.notes.push_back(st.run.id + ": the run did not finish");
      continue;
    }
    const std::string a = (runs_dir / st.run.id).string(), b = (runs_dir / ref).string();
    try {
      const std::vector<int> frames = requested.empty() ? std::vector<int>{} : analysis::clamp_to_shared(requested, a, b);
      const analysis::RunDistance d = analysis::run_distance(a, b, frames);
      row[0] = speedup_cell(a, b);
      row[1] = number_cell(d.hausdorff_max);
      row[2] = number_cell(d.mean_max);
      for (std::size_t k = 0; k < requested.size(); ++k) {
        const int used = std::min(requested[k], d.frames.back());
        double worst = -1;
        for (const auto& r : d.rows)
          if (r.frame == used) worst = std::max(worst, r.distance.hausdorff);
        if (worst >= 0) row[3 + k] = number_cell(worst);
      }
      const core::json j = {{"reference", ref}, {"requested_frames", requested}, {"frames", d.frames},
                            {"distance", analysis::to_json(d)}};
      core::write_file_atomic((runs_dir / st.run.id / "distance.json").string(), j.dump(2) + "\n");
    } catch (const Error& e) {
      t.notes.push_back(st.run.id + ": " + e.what());
    }
  }
  return t;
}

}  // namespace loom::experiments
