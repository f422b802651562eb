#pragma once
// What a study run's folder holds and how `loom run` continues it: the one decision both study
// backends (local processes, Slurm job arrays) take for every run.
#include <string>
#include <vector>

#include "loom/experiments/study/study.hpp"

namespace loom::experiments {

enum class RunFolderState {
  absent,       // no DIR/runs/<id>/scene.json
  other_scene,  // scene.json differs from the run's scene (the study changed)
  unfinished,   // the run's scene, without a summary.json or "interrupted" (killed, stopped, running)
  failed,       // summary.json says "failed"
  completed,    // summary.json says "completed"
};

// DIR/runs/<id>.
std::string study_run_dir(const std::string& out_dir, const StudyRun& run);

// The state of DIR/runs/<id> for `run` (reads only).
RunFolderState run_folder_state(const StudyRun& run, const std::string& out_dir);

// The run's status before it runs: skipped when completed; restart (from frame 0, --overwrite)
// when it failed or its folder is absent or holds another scene; otherwise it is resumed.
StudyRunStatus plan_run(const StudyRun& run, const std::string& out_dir);

// Readies DIR/runs/<id> for a run about to start: the folder, its scene.json, no old summary.json.
void prepare_run_folder(const StudyRun& run, const std::string& out_dir);

// The argument list (argv[0] = loom_exe) that runs `run` in `run_dir`: `loom run SCENE --out DIR`
// with --overwrite when `restart`, else --resume, and --uniform for the uniform baseline.
std::vector<std::string> run_arguments(const StudyRun& run, const std::string& run_dir, const std::string& loom_exe,
                                       bool restart);

}  // namespace loom::experiments
