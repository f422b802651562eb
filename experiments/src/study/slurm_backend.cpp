// Studies on Slurm: job script and manifest, submission, the queue's view, collection.
#include "loom/experiments/study/slurm_backend.hpp"

#include <fcntl.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <set>
#include <sstream>
#include <thread>

#include "loom/core/format.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/study/run_plan.hpp"
#include "loom/experiments/study/run_summary.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {

struct ProgramResult {
  int exit_code = -1;  // 127: could not be started
  std::string output;  // stdout and stderr together
};

// Runs a program (looked up on PATH) with no input and captures its output.
ProgramResult run_program(const std::vector<std::string>& argv) {
  std::vector<std::string> copy = argv;
  std::vector<char*> cargv;
  for (auto& a : copy) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  int fd[2];
  if (pipe(fd) != 0) throw Error("cannot run " + argv[0] + ": pipe: " + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    const int e = errno;
    close(fd[0]), close(fd[1]);
    throw Error("cannot run " + argv[0] + ": fork: " + std::strerror(e));
  }
  if (pid == 0) {
    close(fd[0]);
    const int in = open("/dev/null", O_RDONLY);
    if (in < 0 || dup2(in, 0) < 0 || dup2(fd[1], 1) < 0 || dup2(fd[1], 2) < 0) _exit(127);
    execvp(cargv[0], cargv.data());
    const char* why = std::strerror(errno);
    (void)!write(2, "cannot start: ", 14), (void)!write(2, why, std::strlen(why));
    _exit(127);
  }
  close(fd[1]);
  ProgramResult r;
  char buf[4096];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  close(fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string shown(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

// One word for sh: single-quoted.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

fs::path absolute_dir(const std::string& d) { return fs::absolute(d).lexically_normal(); }
fs::path slurm_dir(const std::string& out_dir) { return absolute_dir(out_dir) / "slurm"; }
fs::path manifest_path(const std::string& out_dir) { return slurm_dir(out_dir) / "manifest.json"; }

core::json read_manifest(const std::string& out_dir) {
  const fs::path p = manifest_path(out_dir);
  core::json m = core::read_json_file(p.string());
  if (!m.is_object() || !m.contains("submissions") || !m["submissions"].is_array())
    throw ParseError(p.string(), 0, "not a loom study Slurm manifest (no \"submissions\" array)");
  return m;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Run id -> (job id, index) of its latest submission.
std::map<std::string, std::pair<std::string, int>> latest_tasks(const core::json& manifest) {
  std::map<std::string, std::pair<std::string, int>> latest;
  for (const auto& sub : manifest["submissions"])
    for (const auto& t : sub.at("tasks")) latest[t.at("run").get<std::string>()] = {sub.at("job_id"), t.at("index")};
  return latest;
}

// The exit code DIR/slurm/exit/<run id> holds (-1: none).
int recorded_exit(const std::string& out_dir, const std::string& run_id) {
  const fs::path p = slurm_dir(out_dir) / "exit" / run_id;
  if (!fs::exists(p)) return -1;
  const std::string s = trimmed(core::read_text_file(p.string()));
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(s);
}

// ": <first line of the failure message>" of a failed run (summary.json's error, else error.txt).
std::string failure_reason(const fs::path& run_dir) {
  std::string why;
  if (fs::exists(run_dir / "summary.json")) why = core::read_json_file((run_dir / "summary.json").string()).value("error", "");
  if (why.empty() && fs::exists(run_dir / "error.txt")) why = core::read_text_file((run_dir / "error.txt").string());
  why = trimmed(why.substr(0, why.find('\n')));
  return why.empty() ? "" : ": " + why;
}

}  // namespace

std::string slurm_job_script(const std::vector<SlurmTask>& tasks, const SlurmSpec& spec, const SlurmOptions& opt) {
  if (tasks.empty()) throw Error("a Slurm job array needs at least one run");
  const fs::path out = absolute_dir(opt.out_dir), dir = slurm_dir(opt.out_dir);
  const std::string name = !spec.job_name.empty() ? spec.job_name
                           : "loom-" + (opt.study_file.empty() ? std::string("study") : fs::path(opt.study_file).stem().string());
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by loom study --backend slurm: one array task per run; " << (dir / "manifest.json").string() << "\n"
    << "# maps the indices to runs.\n"
    << "#SBATCH --job-name=" << (slurm_name_ok(name) ? name : "loom-study") << "\n"
    << "#SBATCH --array=0-" << tasks.size() - 1 << (opt.throttle > 0 ? "%" + std::to_string(opt.throttle) : "") << "\n"
    << "#SBATCH --time=" << spec.time << "\n"
    << "#SBATCH --cpus-per-task=" << spec.cpus_per_task << "\n";
  if (!spec.mem.empty()) s << "#SBATCH --mem=" << spec.mem << "\n";
  if (!spec.partition.empty()) s << "#SBATCH --partition=" << spec.partition << "\n";
  if (!spec.account.empty()) s << "#SBATCH --account=" << spec.account << "\n";
  s << "#SBATCH --output=" << (dir / "logs" / "%A_%a.out").string() << "\n"
    << "#SBATCH --chdir=" << out.string() << "\n";
  for (const auto& e : spec.extra) s << "#SBATCH " << e << "\n";
  s << "set -u\n"
    << "case \"${SLURM_ARRAY_TASK_ID:?not run as a Slurm array task}\" in\n";
  for (const auto& t : tasks) {
    s << "  " << t.index << ") run=" << quoted(t.run_id) << "; dir=" << quoted(t.run_dir) << "; set --";
    for (const auto& a : t.args) s << ' ' << quoted(a);
    s << " ;;\n";
  }
  s << "  *) echo \"no run for array index $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\n"
    << "esac\n"
    << "exits=" << quoted((dir / "exit").string()) << "\n"
    << "mkdir -p \"$exits\"\n"
    << "\"$@\" >\"$dir/log.txt\" 2>&1\n"
    << "rc=$?\n"
    << "echo \"$rc\" >\"$exits/$run.tmp\" && mv \"$exits/$run.tmp\" \"$exits/$run\"\n"
    << "exit \"$rc\"\n";
  return s.str();
}

bool slurm_submitted(const std::string& out_dir) { return fs::exists(manifest_path(out_dir)); }

SlurmQueue query_slurm(const std::string& out_dir, const SlurmCommands& commands, bool with_accounting) {
  SlurmQueue q;
  if (!slurm_submitted(out_dir)) {
    q.known = true;
    return q;
  }
  const core::json manifest = read_manifest(out_dir);
  std::map<std::pair<std::string, int>, std::string> by_task;  // (job, index) -> run, latest only
  std::set<std::string> jobs;
  for (const auto& [run, task] : latest_tasks(manifest)) by_task[task] = run, jobs.insert(task.first);
  if (jobs.empty()) {
    q.known = true;
    return q;
  }
  // The user's jobs, array tasks one per line: "<array job id>|<task index>|<state>".
  std::vector<std::string> argv = {commands.squeue, "--noheader", "--array", "--format=%F|%K|%T"};
  if (const passwd* pw = getpwuid(getuid()); pw && pw->pw_name) argv.push_back(std::string("--user=") + pw->pw_name);
  const ProgramResult r = run_program(argv);
  if (r.exit_code != 0) {
    q.error = shown(argv) + " (exit " + std::to_string(r.exit_code) + "): " + trimmed(r.output);
    return q;
  }
  q.known = true;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    const auto a = line.find('|'), b = line.find('|', a == std::string::npos ? a : a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string job = trimmed(line.substr(0, a)), index = trimmed(line.substr(a + 1, b - a - 1));
    if (!jobs.count(job) || index.empty() || index.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto it = by_task.find({job, std::stoi(index)});
    if (it != by_task.end()) q.active[it->second] = lower(trimmed(line.substr(b + 1)));
  }
  if (!with_accounting) return q;
  std::string list;
  for (const auto& j : jobs) list += (list.empty() ? "" : ",") + j;
  const ProgramResult acct =
      run_program({commands.sacct, "--noheader", "--parsable2", "--allocations", "--jobs=" + list, "--format=JobID,State"});
  if (acct.exit_code != 0) return q;  // no accounting on this cluster: the folders tell
  std::istringstream alines(acct.output);
  for (std::string line; std::getline(alines, line);) {
    const auto bar = line.find('|'), us = line.find('_');
    if (bar == std::string::npos || us == std::string::npos || us > bar) continue;
    const std::string index = line.substr(us + 1, bar - us - 1);
    if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto it = by_task.find({line.substr(0, us), std::stoi(index)});
    if (it != by_task.end() && !q.active.count(it->second)) q.ended[it->second] = trimmed(line.substr(bar + 1));
  }
  return q;
}

SlurmSubmission submit_study_to_slurm(const std::vector<StudyRun>& runs, const SlurmSpec& spec,
                                      const SlurmOptions& opt) {
  if (opt.throttle < 0) throw Error("--jobs must be at least 1");
  const fs::path out = absolute_dir(opt.out_dir), dir = slurm_dir(opt.out_dir);
  const std::string loom = fs::absolute(opt.loom_exe).lexically_normal().string();
  core::json manifest = slurm_submitted(opt.out_dir)
                            ? read_manifest(opt.out_dir)
                            : core::json{{"study", opt.study_file.empty() ? "" : fs::absolute(opt.study_file).lexically_normal().string()},
                                         {"out", out.string()},
                                         {"submissions", core::json::array()}};
  const SlurmQueue queue = query_slurm(opt.out_dir, opt.commands, false);
  if (!queue.known)
    throw Error("cannot ask Slurm which runs of " + out.string() + "'s earlier submissions still run, so nothing was "
                "submitted: " + queue.error);
  SlurmSubmission result;
  std::vector<SlurmTask> tasks;
  std::vector<const StudyRun*> todo;
  for (const auto& run : runs) {
    StudyRunStatus st;
    if (const auto it = queue.active.find(run.id); it != queue.active.end()) {
      st.run = run;
      st.state = it->second;
      st.exit_code = -1;
      result.in_flight.push_back(run.id);
    } else {
      st = plan_run(run, out.string());
      if (!st.skipped) {
        SlurmTask t;
        t.index = static_cast<int>(tasks.size());
        t.run_id = run.id;
        t.run_dir = study_run_dir(out.string(), run);
        t.args = run_arguments(run, t.run_dir, loom, st.restart);
        tasks.push_back(std::move(t));
        todo.push_back(&run);
        st.state = "submitted";
        st.exit_code = -1;
      }
    }
    result.statuses.push_back(std::move(st));
  }
  if (tasks.empty()) return result;

  fs::create_directories(dir / "logs");
  fs::create_directories(dir / "exit");
  for (const StudyRun* run : todo) {
    prepare_run_folder(*run, out.string());
    fs::remove(dir / "exit" / run->id);
  }
  const std::size_t k = manifest["submissions"].size() + 1;
  result.script = (dir / ("array_" + std::to_string(k) + ".sh")).string();
  SlurmOptions abs = opt;
  abs.out_dir = out.string();
  core::write_file_atomic(result.script, slurm_job_script(tasks, spec, abs));
  const std::vector<std::string> argv = {opt.commands.sbatch, "--parsable", result.script};
  const ProgramResult r = run_program(argv);
  const std::string answer = trimmed(r.output);
  const std::string job = answer.substr(0, answer.find_first_not_of("0123456789"));
  if (r.exit_code != 0 || job.empty())
    throw Error(shown(argv) + " failed (exit " + std::to_string(r.exit_code) + "): " +
                (answer.empty() ? std::string("no output") : answer) + "; nothing was recorded in " +
                (dir / "manifest.json").string());
  core::json sub = {{"job_id", job},
                    {"script", fs::path(result.script).filename().string()},
                    {"submitted", utc_now()},
                    {"loom", loom},
                    {"throttle", opt.throttle},
                    {"slurm", core::params_to_json(spec)},
                    {"tasks", core::json::array()}};
  for (const auto& t : tasks) {
    sub["tasks"].push_back({{"index", t.index}, {"run", t.run_id}, {"args", t.args}});
    result.submitted.push_back(t.run_id);
  }
  manifest["submissions"].push_back(std::move(sub));
  core::write_file_atomic((dir / "manifest.json").string(), manifest.dump(2) + "\n");
  result.job_id = job;
  return result;
}

SlurmCollection collect_slurm_study(const std::vector<StudyRun>& runs, const SlurmOptions& opt) {
  const fs::path out = absolute_dir(opt.out_dir);
  if (!slurm_submitted(opt.out_dir))
    throw Error(out.string() + " was never submitted to Slurm (no " + manifest_path(opt.out_dir).string() +
                "); loom study STUDY.json --out " + opt.out_dir + " --backend slurm submits it");
  const auto latest = latest_tasks(read_manifest(opt.out_dir));
  const SlurmQueue queue = query_slurm(opt.out_dir, opt.commands, true);
  SlurmCollection c;
  if (!queue.known) c.queue_note = "Slurm's queue unknown, states from the run folders only: " + queue.error;
  for (const auto& run : runs) {
    StudyRunStatus st;
    st.run = run;
    const int code = recorded_exit(out.string(), run.id);
    RunFolderState state = run_folder_state(run, out.string());
    const fs::path dir = study_run_dir(out.string(), run);
    // As the local backend does: a run that exited 0 without a summary.json gets one from telemetry.
    if (state == RunFolderState::unfinished && code == 0 && !queue.active.count(run.id) &&
        fs::exists(dir / "telemetry.jsonl") && !fs::exists(dir / "summary.json")) {
      write_run_summary(dir.string());
      state = run_folder_state(run, out.string());
    }
    if (state == RunFolderState::completed) {  // even while Slurm still lists its task as completing
      st.exit_code = 0;
    } else if (const auto it = queue.active.find(run.id); it != queue.active.end()) {
      st.state = it->second;
    } else if (state == RunFolderState::failed) {
      st.exit_code = code > 0 ? code : 1;
    } else if (!latest.count(run.id)) {
      st.state = "not submitted";
    } else {
      st.state = "not finished";
      if (const auto e = queue.ended.find(run.id); e != queue.ended.end()) st.state += " (Slurm: " + e->second + ")";
      else if (code >= 0) st.state += " (exit " + std::to_string(code) + ")";
      if (state == RunFolderState::other_scene) st.state = "not finished (the folder holds another scene)";
    }
    if (!st.state.empty()) st.exit_code = -1;
    if (st.exit_code != 0)
      c.incomplete.push_back(run.id + ": " +
                             (st.state.empty() ? "failed (exit " + std::to_string(st.exit_code) + ")" + failure_reason(dir)
                                               : st.state));
    c.statuses.push_back(std::move(st));
  }
  return c;
}

void wait_for_slurm(const SlurmOptions& opt, double poll_s, double timeout_s,
                    const std::function<void(const SlurmQueue&)>& on_tick) {
  if (!(poll_s > 0)) throw Error("Slurm poll interval must be positive, got " + num(poll_s));
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    const SlurmQueue q = query_slurm(opt.out_dir, opt.commands, false);
    if (!q.known) throw Error("cannot ask Slurm whether the study's jobs still run: " + q.error);
    if (on_tick) on_tick(q);
    if (q.active.empty()) return;
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (timeout_s > 0 && waited > timeout_s)
      throw Error(std::to_string(q.active.size()) + " runs still queued or running after " + num(timeout_s) + " s");
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }
}

}  // namespace loom::experiments
