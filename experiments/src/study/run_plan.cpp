// A study run's folder state and the `loom run` arguments that continue it.
#include "loom/experiments/study/run_plan.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "loom/core/obj_io.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {
std::string scene_text(const StudyRun& run) { return run.scene.dump(2) + "\n"; }
std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

std::string study_run_dir(const std::string& out_dir, const StudyRun& run) {
  return (fs::path(out_dir) / "runs" / run.id).string();
}

RunFolderState run_folder_state(const StudyRun& run, const std::string& out_dir) {
  const fs::path dir = study_run_dir(out_dir, run);
  if (!fs::exists(dir / "scene.json")) return RunFolderState::absent;
  if (read_all(dir / "scene.json") != scene_text(run)) return RunFolderState::other_scene;
  if (!fs::exists(dir / "summary.json")) return RunFolderState::unfinished;
  const std::string status = core::read_json_file((dir / "summary.json").string()).value("status", "");
  if (status == "completed") return RunFolderState::completed;
  if (status == "failed") return RunFolderState::failed;
  return RunFolderState::unfinished;
}

StudyRunStatus plan_run(const StudyRun& run, const std::string& out_dir) {
  StudyRunStatus st;
  st.run = run;
  const RunFolderState s = run_folder_state(run, out_dir);
  st.skipped = s == RunFolderState::completed;
  st.restart = s == RunFolderState::absent || s == RunFolderState::other_scene || s == RunFolderState::failed;
  return st;
}

void prepare_run_folder(const StudyRun& run, const std::string& out_dir) {
  const fs::path dir = study_run_dir(out_dir, run);
  fs::create_directories(dir);
  fs::remove(dir / "summary.json");
  core::write_file_atomic((dir / "scene.json").string(), scene_text(run));
}

std::vector<std::string> run_arguments(const StudyRun& run, const std::string& run_dir, const std::string& loom_exe,
                                       bool restart) {
  std::vector<std::string> args = {loom_exe, "run", (fs::path(run_dir) / "scene.json").string(), "--out", run_dir,
                                   restart ? "--overwrite" : "--resume"};
  if (run.uniform) args.push_back("--uniform");
  return args;
}

}  // namespace loom::experiments
