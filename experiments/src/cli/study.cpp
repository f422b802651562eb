// loom study STUDY.json --out DIR [--jobs J] [--dry-run]; loom compare RUN_A RUN_B.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <optional>
#include <ostream>

#include "loom/core/errors.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/experiments/study/study.hpp"
#include "loom/experiments/study/study_plots.hpp"
#include "loom/experiments/progress.hpp"
#include "study_slurm.hpp"
#include "compare_distance.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {
std::string self_exe() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw Error("cannot find the loom program (/proc/self/exe)");
  return p.string();
}
}  // namespace

void write_study_outputs(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir, std::ostream& out) {
  write_study_summary(statuses, out_dir);
  const StudyPlotsResult plots = write_study_plots(statuses, out_dir);
  out << "plots: " << plots.written.size() << " PNG files in " << (fs::path(out_dir) / "plots").string() << "\n";
  for (const auto& m : plots.missing) out << "  not plotted: " << m << "\n";
}

int cmd_study(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"out", true}, {"jobs", true}, {"dry-run", false}, {"backend", true}, {"collect", false}, {"wait", false}});
  if (args.positional().size() != 1 || !args.has("out"))
    throw Error("usage: loom study STUDY.json --out DIR [--jobs J] [--dry-run] [--backend local|slurm] [--collect] [--wait]");
  const std::string path = args.positional()[0];
  StudySpec spec = load_study(path);
  std::vector<StudyRun> runs = expand_study(spec, fs::path(path).parent_path().string());
  if (args.has("dry-run")) {
    for (const auto& v : spec.static_remesh.variants.empty() ? std::vector<StaticVariantSpec>{{"default", {}}}
                                                             : spec.static_remesh.variants)
      for (double r : spec.static_remesh.ratios)
        for (double a : spec.static_remesh.angles_deg) out << "static " << v.name << " " << r << ":1 at " << a << " deg\n";
    for (const auto& r : runs) out << r.id << (r.uniform ? " (uniform)" : "") << "\n";
    return 0;
  }
  // The static part runs in-process first (seconds); the scenes' runs follow.
  if (!spec.static_remesh.ratios.empty()) {
    const auto results = run_static_remesh_study(spec.static_remesh);
    const auto pngs = write_static_remesh_outputs(spec.static_remesh, results, args.get("out"));
    out << "static remeshing: " << results.size() << " cases in " << (fs::path(args.get("out")) / "static").string()
        << "/summary.md, " << pngs.size() << " histograms\n";
    if (runs.empty()) return 0;
  }
  if (args.has("backend") || args.has("collect") || args.has("wait"))
    if (auto code = cmd_study_slurm(path, spec, runs, args, self_exe(), out, err)) return *code;
  StudyOptions opt;
  opt.out_dir = args.get("out");
  opt.jobs = static_cast<int>(args.get_int("jobs", 1));
  opt.loom_exe = self_exe();
  // Progress in frames over every run (telemetry lines written so far; frame 0 is the start).
  const fs::path out_dir(opt.out_dir);
  long total_frames = 0;
  for (const auto& r : runs) total_frames += std::max(0, r.scene.value("end_frame", 0));
  auto frames_done = [&] {
    long done = 0;
    for (const auto& r : runs) {
      std::ifstream in(out_dir / "runs" / r.id / "telemetry.jsonl");
      long lines = 0;
      for (std::string line; std::getline(in, line);) lines += !line.empty();
      done += std::clamp(lines - 1, 0L, static_cast<long>(std::max(0, r.scene.value("end_frame", 0))));
    }
    return done;
  };
  const long already = frames_done();
  ProgressReporter progress(out, total_frames - already, "loom study");
  const bool tty = progress.terminal();
  opt.on_tick = [&] { progress.update(frames_done() - already); };
  auto statuses = run_study(runs, opt, [&](const StudyRunStatus& s, int done, int total) {
    out << (tty ? "\r\x1b[2K" : "") << "[" << done << "/" << total << "] " << s.run.id << ": "
        << (s.skipped ? "already finished" : s.exit_code == 0 ? "ok" : "FAILED (exit " + std::to_string(s.exit_code) + ", see log.txt)")
        << "\n" << std::flush;
  });
  progress.update(frames_done() - already);
  progress.finish();
  write_study_outputs(statuses, opt.out_dir, out);
  int failed = 0;
  for (const auto& s : statuses) failed += s.exit_code != 0;
  out << "study: " << statuses.size() << " runs, " << failed << " failed; summary in "
      << (fs::path(opt.out_dir) / "summary.md").string() << "\n";
  if (failed) err << "loom study: " << failed << " run(s) failed\n";
  return failed ? 1 : 0;
}

int cmd_compare(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"json", false}, {"distance", false}, {"frames", true}});
  if (args.positional().size() != 2) throw Error("usage: loom compare RUN_A RUN_B [--json] [--distance [--frames K,...]]");
  if (args.has("frames") && !args.has("distance")) throw Error("--frames needs --distance");
  const std::string a_dir = args.positional()[0], b_dir = args.positional()[1];
  core::json a = load_run_summary(a_dir), b = load_run_summary(b_dir);
  std::optional<analysis::RunDistance> distance;
  if (args.has("distance"))
    distance = analysis::run_distance(a_dir, b_dir, args.has("frames") ? parse_frame_list(args.get("frames"), "frames")
                                                                        : std::vector<int>{});
  // A run that was interrupted, killed or is still running has fewer frames than its scene asks
  // for: say so, and mark it in the JSON, rather than compare it silently.
  for (auto [dir, s] : {std::pair<const std::string&, core::json&>{a_dir, a}, {b_dir, b}}) {
    if (run_ended(s)) continue;
    s["completed"] = false;
    err << "loom compare: warning: " << dir << " is incomplete ("
        << (s.contains("status") ? "status " + s["status"].get<std::string>() : std::string("no summary.json"))
        << ", " << s.value("frames", 0) << " frames); loom run SCENE --out " << dir << " --resume continues it\n";
  }
  struct Row {
    std::string label;
    std::string key;
    bool share;
  };
  std::vector<Row> rows = {{"frames", "frames", false},
                           {"vertices (mean)", "vertices_mean", false},
                           {"vertices (max)", "vertices_max", false},
                           {"faces (mean)", "faces_mean", false},
                           {"s per frame (median)", "s_per_frame_median", false},
                           {"wall s (total)", "wall_s", false},
                           {"remeshing share", "remeshing", true}};
  // The share of every other phase either run recorded (assembly, linear_solve, collisions, ...).
  std::vector<std::string> phases;
  for (const core::json* s : {&a, &b})
    if (s->contains("phase_shares") && (*s)["phase_shares"].is_object())
      for (auto it = (*s)["phase_shares"].begin(); it != (*s)["phase_shares"].end(); ++it)
        if (it.key() != "remeshing" && std::find(phases.begin(), phases.end(), it.key()) == phases.end())
          phases.push_back(it.key());
  for (const auto& ph : phases) rows.push_back({ph + " share", ph, true});
  for (const auto& q : quality_keys()) rows.push_back({q.summary_key, std::string(q.summary_key) + "_median", false});
  rows.push_back({"penetrations", "penetrations_total", false});
  auto value = [](const core::json& s, const Row& r) -> core::json {
    if (r.share) return s.contains("phase_shares") && s["phase_shares"].contains(r.key) ? s["phase_shares"][r.key] : core::json();
    return s.contains(r.key) ? s[r.key] : core::json();
  };
  if (args.has("json")) {
    core::json j;
    for (const auto& r : rows) j[r.label] = {{"a", value(a, r)}, {"b", value(b, r)}};
    if (distance) j["distance"] = analysis::to_json(*distance);
    out << j.dump(2) << "\n";
    return 0;
  }
  auto fmt = [](const core::json& v) {
    if (!v.is_number()) return std::string("-");
    std::ostringstream os;
    os << std::setprecision(5) << v.get<double>();
    return os.str();
  };
  out << std::left << std::setw(24) << "" << std::setw(16) << "A" << std::setw(16) << "B" << "A/B\n";
  out << std::setw(24) << "run" << std::setw(16) << fs::path(a_dir).filename().string() << std::setw(16)
      << fs::path(b_dir).filename().string() << "\n";
  for (const auto& r : rows) {
    core::json va = value(a, r), vb = value(b, r);
    std::string ratio = "-";
    if (va.is_number() && vb.is_number() && vb.get<double>() != 0.0) ratio = fmt(va.get<double>() / vb.get<double>());
    out << std::setw(24) << r.label << std::setw(16) << fmt(va) << std::setw(16) << fmt(vb) << ratio << "\n";
  }
  if (distance) print_distance_table(*distance, out);
  return 0;
}

}  // namespace loom::experiments
