#pragma once
// Studies on Slurm: the runs a study has not completed go to the cluster as one job array, and
// their results come back into the same summary as the local backend's. DIR/slurm/ holds
// array_<K>.sh (the K-th submission's job script), manifest.json (every submission: its job id,
// and per array index the run and its exact `loom run` argument list), logs/ (Slurm's output per
// task) and exit/<run id> (the exit code of the run's last `loom run`). docs/STUDIES.md.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "loom/experiments/study/study.hpp"

namespace loom::experiments {

// The Slurm programs, looked up on PATH unless given with a path (tests substitute their own).
struct SlurmCommands {
  std::string sbatch = "sbatch", squeue = "squeue", sacct = "sacct";
};

struct SlurmOptions {
  std::string out_dir;     // the study folder
  std::string loom_exe;    // the loom program the jobs run (made absolute)
  std::string study_file;  // recorded in the manifest; names the job (loom-<stem>) by default
  int throttle = 0;        // at most this many tasks at once (--array=0-N%throttle); 0: no limit
  SlurmCommands commands;
};

// One array task: its index, its run and the run's `loom run` argument list.
struct SlurmTask {
  int index = 0;
  std::string run_id;
  std::string run_dir;
  std::vector<std::string> args;
};

// The job script for `tasks` (indices 0..n-1): #SBATCH lines for the array, the resources of
// `spec`, Slurm's output to DIR/slurm/logs/%A_%a.out; each task runs its argument list with
// output to RUN_DIR/log.txt and records the exit code in DIR/slurm/exit/<run id>.
std::string slurm_job_script(const std::vector<SlurmTask>& tasks, const SlurmSpec& spec, const SlurmOptions& opt);

// DIR/slurm/manifest.json exists: the study was submitted at least once.
bool slurm_submitted(const std::string& out_dir);

// What Slurm says about the runs of the study's submissions (the latest task of each run).
struct SlurmQueue {
  bool known = false;                         // squeue answered
  std::string error;                          // otherwise why not (the command and its output)
  std::map<std::string, std::string> active;  // run id -> "pending", "running", ... (still queued)
  std::map<std::string, std::string> ended;   // run id -> sacct's state ("TIMEOUT", ...) when sacct answers
};
SlurmQueue query_slurm(const std::string& out_dir, const SlurmCommands& commands, bool with_accounting);

struct SlurmSubmission {
  std::vector<StudyRunStatus> statuses;  // every run; completed ones skipped, queued ones with their state
  std::vector<std::string> submitted;    // run ids in array index order
  std::vector<std::string> in_flight;    // runs of earlier submissions still queued or running
  std::string job_id;                    // the new array's job id ("" when nothing was submitted)
  std::string script;                    // its job script
};

// Submits every run that is neither completed nor still queued or running from an earlier
// submission as one job array (`sbatch --parsable`), with the same --resume/--overwrite decisions
// as the local backend, and appends the submission to the manifest. Does not wait. Throws
// loom::Error when squeue cannot say what still runs from an earlier submission, or sbatch fails
// (its output in the message; nothing recorded).
SlurmSubmission submit_study_to_slurm(const std::vector<StudyRun>& runs, const SlurmSpec& spec,
                                      const SlurmOptions& opt);

struct SlurmCollection {
  std::vector<StudyRunStatus> statuses;  // for write_study_summary: finished runs as the local backend has them
  std::vector<std::string> incomplete;   // "<run id>: <state>" of every run not completed
  std::string queue_note;                // why squeue could not be asked ("" when it answered)
};

// The study's runs as their folders and Slurm have them: completed (exit 0), failed (exit code
// from DIR/slurm/exit, else 1), or with `state` "pending", "running", ... (queued), "not finished"
// (with Slurm's or the exit code's reason when known) or "not submitted". Throws loom::Error when
// the study was never submitted.
SlurmCollection collect_slurm_study(const std::vector<StudyRun>& runs, const SlurmOptions& opt);

// Polls squeue every `poll_s` until no run of the study is queued or running (`on_tick` at each
// poll); throws loom::Error when squeue cannot be asked or after `timeout_s` (0: no limit).
void wait_for_slurm(const SlurmOptions& opt, double poll_s, double timeout_s,
                    const std::function<void(const SlurmQueue&)>& on_tick);

}  // namespace loom::experiments
