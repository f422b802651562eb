// loom study STUDY.json --out DIR --backend slurm [--jobs J] [--wait] | --collect.
#include "study_slurm.hpp"

#include <filesystem>
#include <map>

#include "loom/core/errors.hpp"
#include "loom/experiments/study/slurm_backend.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {

constexpr double kWaitPollS = 5.0;  // s between squeue calls of --wait

// summary.csv, summary.md and plots of what the folders and Slurm hold; exit 0 when every run completed.
int collect(const std::vector<StudyRun>& runs, const SlurmOptions& opt, std::ostream& out, std::ostream& err) {
  const SlurmCollection c = collect_slurm_study(runs, opt);
  if (!c.queue_note.empty()) err << "loom study: " << c.queue_note << "\n";
  write_study_outputs(c.statuses, opt.out_dir, out);
  for (const auto& s : c.incomplete) out << "  " << s << "\n";
  out << "study: " << c.statuses.size() << " runs, " << c.statuses.size() - c.incomplete.size() << " completed, "
      << c.incomplete.size() << " not; summary in " << (fs::path(opt.out_dir) / "summary.md").string() << "\n";
  if (!c.incomplete.empty()) err << "loom study: " << c.incomplete.size() << " run(s) not completed\n";
  return c.incomplete.empty() ? 0 : 1;
}

std::string state_counts(const SlurmQueue& q) {
  std::map<std::string, int> n;
  for (const auto& [run, state] : q.active) ++n[state];
  std::string s;
  for (const auto& [state, count] : n) s += (s.empty() ? "" : ", ") + std::to_string(count) + " " + state;
  return s.empty() ? "none queued or running" : s;
}

}  // namespace

std::optional<int> cmd_study_slurm(const std::string& study_file, const StudySpec& spec,
                                   const std::vector<StudyRun>& runs, const Args& args, const std::string& loom_exe,
                                   std::ostream& out, std::ostream& err) {
  const bool collecting = args.has("collect");
  const std::string backend = args.get("backend", collecting ? "slurm" : "local");
  if (backend != "local" && backend != "slurm") throw Error("--backend: unknown backend '" + backend + "' (local or slurm)");
  if (backend == "local") {
    if (collecting || args.has("wait")) throw Error("--collect and --wait are for --backend slurm");
    return std::nullopt;
  }
  SlurmOptions opt;
  opt.out_dir = args.get("out");
  opt.loom_exe = loom_exe;
  opt.study_file = study_file;
  if (args.has("jobs")) {
    const long j = args.get_int("jobs", 0);
    if (j < 1) throw Error("--jobs must be at least 1, got " + std::to_string(j));
    opt.throttle = static_cast<int>(j);
  }
  if (collecting) {
    if (args.has("wait")) wait_for_slurm(opt, kWaitPollS, 0, {});
    return collect(runs, opt, out, err);
  }
  const SlurmSubmission s = submit_study_to_slurm(runs, spec.slurm, opt);
  const std::size_t done = runs.size() - s.submitted.size() - s.in_flight.size();
  if (!s.job_id.empty())
    out << "slurm: submitted " << s.submitted.size() << " runs as job array " << s.job_id << " (" << s.script << ")\n";
  else
    out << "slurm: nothing to submit\n";
  if (!s.in_flight.empty()) out << "slurm: " << s.in_flight.size() << " runs still queued or running from earlier submissions\n";
  out << "slurm: " << done << " of " << runs.size() << " runs completed before\n";
  if (s.job_id.empty() && s.in_flight.empty()) return collect(runs, opt, out, err);
  if (!args.has("wait")) {
    out << "slurm: loom study " << study_file << " --out " << opt.out_dir
        << " --collect gathers the results (or this command again, which submits only what is incomplete)\n";
    return 0;
  }
  std::string last;
  wait_for_slurm(opt, kWaitPollS, 0, [&](const SlurmQueue& q) {
    const std::string now = state_counts(q);
    if (now != last) out << "slurm: " << now << "\n" << std::flush;
    last = now;
  });
  return collect(runs, opt, out, err);
}

}  // namespace loom::experiments
