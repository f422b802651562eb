// Running a study's variants as parallel `loom run` processes, resumably.
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "loom/core/obj_io.hpp"
#include "loom/experiments/stop_signals.hpp"
#include "loom/experiments/study/run_plan.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/experiments/study/study.hpp"

extern char** environ;

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {

// Starts `loom run` for one variant: output to DIR/log.txt, no input. `--resume` continues a
// variant an earlier study left unfinished (or starts it afresh); `restart` (a failed run, or
// another scene in the folder) starts it again with --overwrite. The child is tied to this
// process: it receives SIGTERM when the study process dies, however it dies, and then stops at
// the end of its frame with "completed": false, to be resumed by the next `loom study`.
pid_t spawn_run(const StudyRun& r, const fs::path& dir, const std::string& loom_exe, bool restart) {
  std::vector<std::string> args = run_arguments(r, dir.string(), loom_exe, restart);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = (dir / "log.txt").string();
  const pid_t parent = getpid();
  int pipefd[2];  // reports a failed exec (its errno) to the parent; closed on a successful exec
  if (pipe2(pipefd, O_CLOEXEC) != 0) throw Error("cannot start run " + r.id + ": pipe: " + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(pipefd[0]), close(pipefd[1]);
    throw Error("cannot start " + loom_exe + " for run " + r.id + ": fork: " + std::strerror(e));
  }
  if (pid == 0) {  // the child: only async-signal-safe calls until exec
    close(pipefd[0]);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the study died before the tie was made
    const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int in = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (out < 0 || in < 0 || dup2(out, 1) < 0 || dup2(out, 2) < 0 || dup2(in, 0) < 0) {
      const int e = errno;
      (void)!write(pipefd[1], &e, sizeof e);
      _exit(127);
    }
    execve(loom_exe.c_str(), argv.data(), environ);
    const int e = errno;
    (void)!write(pipefd[1], &e, sizeof e);
    _exit(127);
  }
  close(pipefd[1]);
  int child_errno = 0;
  const ssize_t got = read(pipefd[0], &child_errno, sizeof child_errno);
  close(pipefd[0]);
  if (got == static_cast<ssize_t>(sizeof child_errno)) {
    waitpid(pid, nullptr, 0);
    throw Error("cannot start " + loom_exe + " for run " + r.id + ": " + std::strerror(child_errno));
  }
  return pid;
}

}  // namespace

std::vector<StudyRunStatus> run_study(const std::vector<StudyRun>& runs, const StudyOptions& opt,
                                      const std::function<void(const StudyRunStatus&, int, int)>& progress) {
  if (opt.jobs < 1) throw Error("--jobs must be at least 1");
  if (!(opt.poll_interval_s > 0)) throw Error("study poll interval must be positive");
  fs::create_directories(fs::path(opt.out_dir) / "runs");
  std::vector<StudyRunStatus> statuses(runs.size());
  std::vector<std::size_t> todo;
  int done = 0;
  const int total = static_cast<int>(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    // Skipped: the same scene completed. A failed run runs again from the start; an interrupted
    // or killed one (or one of another scene) is continued or restarted by `loom run --resume`.
    statuses[i] = plan_run(runs[i], opt.out_dir);
    if (statuses[i].skipped) {
      ++done;
      if (progress) progress(statuses[i], done, total);
      continue;
    }
    prepare_run_folder(runs[i], opt.out_dir);
    todo.push_back(i);
  }

  // SIGINT/SIGTERM: no new runs; the running ones get SIGTERM and stop at the end of a frame.
  StopSignals handlers(/*second_kills=*/false);
  bool stopping = false;
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while ((next < todo.size() && !stopping) || !running.empty()) {
    if (StopSignals::requested() && !stopping) {
      stopping = true;
      for (const auto& [pid, i] : running) kill(pid, SIGTERM);
    }
    while (!stopping && next < todo.size() && static_cast<int>(running.size()) < opt.jobs) {
      std::size_t i = todo[next++];
      fs::path dir = fs::path(opt.out_dir) / "runs" / runs[i].id;
      running[spawn_run(runs[i], dir, opt.loom_exe, statuses[i].restart)] = i;
    }
    int status = 0;
    pid_t pid = 0;
    while ((pid = waitpid(-1, &status, WNOHANG)) == 0) {
      if (StopSignals::requested() && !stopping) break;
      if (opt.on_tick) opt.on_tick();
      usleep(static_cast<useconds_t>(opt.poll_interval_s * 1e6));
    }
    if (pid == 0) continue;  // a signal came: pass it on above
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    std::size_t i = it->second;
    running.erase(it);
    statuses[i].exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    fs::path dir = fs::path(opt.out_dir) / "runs" / runs[i].id;
    if (statuses[i].exit_code == 0 && fs::exists(dir / "telemetry.jsonl") && !fs::exists(dir / "summary.json"))
      write_run_summary(dir.string());
    ++done;
    if (progress) progress(statuses[i], done, total);
  }
  if (stopping)
    throw Error(std::string("stopped by ") + StopSignals::name(StopSignals::requested()) + " with " +
                std::to_string(todo.size() - next) + " runs not started; the stopped runs say \"completed\": false "
                "in their summary.json; run the same loom study command again to resume them");
  return statuses;
}

namespace {

struct Column {
  const char* header;
  const char* key;  // summary key; nullptr for computed columns
};

const std::vector<Column>& columns() {
  static const std::vector<Column> c = {
      {"frames", "frames"},
      {"faces_mean", "faces_mean"},
      {"faces_max", "faces_max"},
      {"vertices_mean", "vertices_mean"},
      {"s_per_frame_median", "s_per_frame_median"},
      {"remesh_share", nullptr},
      {"metric_min_angle_p5", "metric_min_angle_p5_median"},
      {"metric_min_angle_p5_worst", "metric_min_angle_p5_worst"},
      {"metric_min_angle_min_worst", "metric_min_angle_min_worst"},
      {"material_aspect_min_worst", "material_aspect_min_worst"},
      {"improve_share", "improve_share"},
      {"relocation_world_max", "relocation_world_max"},
      {"world_min_angle_p5", "world_min_angle_p5_median"},
      {"edge_share_le_1", "edge_share_le_1_median"},
      {"penetrations", "penetrations_total"},
      {"max_stretch", "max_stretch_max"},
      {"max_stretch_p99", "max_stretch_p99_max"},
      {"impacts", "impacts_total"},
      {"invariants_ok", "invariants_ok"},
  };
  return c;
}

std::string cell(const core::json& s, const Column& c) {
  const core::json* v = nullptr;
  core::json share;
  if (!c.key) {
    if (s.contains("phase_shares") && s["phase_shares"].contains("remeshing")) share = s["phase_shares"]["remeshing"];
    v = share.is_null() ? nullptr : &share;
  } else if (s.contains(c.key)) {
    v = &s[c.key];
  }
  if (!v) return "";
  if (v->is_boolean()) return v->get<bool>() ? "true" : "false";
  if (v->is_number()) {
    std::ostringstream os;
    os.precision(4);
    os << v->get<double>();
    return os.str();
  }
  return v->dump();
}

// With repeated variants: per (scene, variant) the median over its finished repeats of the time
// per frame (with min and max) and of the mean vertex count. `summaries[i]` is run i's summary
// (null when it has none).
void write_repeat_medians(const std::vector<StudyRunStatus>& statuses, const std::vector<core::json>& summaries,
                          std::ostream& md) {
  std::vector<std::pair<std::string, std::string>> order;  // (scene, base variant), first seen
  std::map<std::pair<std::string, std::string>, std::vector<core::json>> groups;
  bool repeated = false;
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    const StudyRunStatus& st = statuses[i];
    repeated |= !st.run.base_variant.empty() && st.run.base_variant != st.run.variant;
    const auto key = std::make_pair(fs::path(st.run.scene_file).stem().string(), st.run.base_variant);
    if (!groups.count(key)) order.push_back(key);
    auto& g = groups[key];
    if (st.exit_code == 0 && summaries[i].is_object()) g.push_back(summaries[i]);
  }
  if (!repeated) return;
  md << "\n## Medians over repeats\n\n| variant | scene | runs | vertices_mean | s_per_frame_median | min | max |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (const auto& key : order) {
    std::vector<double> t, v;
    for (const auto& s : groups[key]) {
      if (s.contains("s_per_frame_median") && s["s_per_frame_median"].is_number()) t.push_back(s["s_per_frame_median"]);
      if (s.contains("vertices_mean") && s["vertices_mean"].is_number()) v.push_back(s["vertices_mean"]);
    }
    md << "| " << key.second << " | " << key.first << " | " << t.size() << " | ";
    if (t.empty() || v.empty()) {
      md << " | | | |\n";
      continue;
    }
    std::ostringstream row;
    row.precision(4);
    row << median(v) << " | " << median(t) << " | " << *std::min_element(t.begin(), t.end()) << " | "
        << *std::max_element(t.begin(), t.end()) << " |\n";
    md << row.str();
  }
}

}  // namespace

void write_study_summary(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir) {
  std::ostringstream csv, md;
  csv << "variant,scene,status";
  md << "| variant | scene | status";
  for (const auto& c : columns()) csv << ',' << c.header, md << " | " << c.header;
  const StudyDistanceTable distances = study_distance_table(statuses, out_dir);
  for (const auto& h : distances.headers) csv << ',' << h, md << " | " << h;
  csv << '\n';
  md << " |\n|---|---|---";
  for (std::size_t i = 0; i < columns().size() + distances.headers.size(); ++i) md << "|---";
  md << "|\n";
  std::vector<core::json> summaries;
  summaries.reserve(statuses.size());
  for (const auto& st : statuses) {
    fs::path dir = fs::path(out_dir) / "runs" / st.run.id;
    core::json& s = summaries.emplace_back();
    std::string status = st.exit_code == 0 ? "ok" : "failed (exit " + std::to_string(st.exit_code) + ")";
    try {
      s = load_run_summary(dir.string());
    } catch (const Error&) {
      if (st.exit_code == 0) status = "no telemetry";
    }
    if (!st.state.empty()) status = st.state;
    std::string scene = fs::path(st.run.scene_file).stem().string();
    csv << st.run.variant << ',' << scene << ',' << status;
    md << "| " << st.run.variant << " | " << scene << " | " << status;
    for (const auto& c : columns()) {
      std::string v = s.is_object() ? cell(s, c) : "";
      csv << ',' << v;
      md << " | " << v;
    }
    if (!distances.headers.empty())
      for (const auto& v : distances.cells[summaries.size() - 1]) csv << ',' << v, md << " | " << v;
    csv << '\n';
    md << " |\n";
  }
  write_repeat_medians(statuses, summaries, md);
  for (const auto& note : distances.notes) md << "\ndistance not computed: " << note << "\n";
  core::write_file_atomic((fs::path(out_dir) / "summary.csv").string(), csv.str());
  core::write_file_atomic((fs::path(out_dir) / "summary.md").string(), md.str());
}

}  // namespace loom::experiments
