#pragma once
// Studies: sets of variants of one or more scenes (sizing criteria switched off in turn, tensor
// maximum against sum, sweeps of any parameter by key path, the uniform baseline), run as
// parallel `loom run` processes, resumable, summarised in DIR/summary.csv and DIR/summary.md.
// See docs/STUDIES.md for the file format.
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/experiments/study/slurm_spec.hpp"
#include "loom/experiments/study/static_remesh_study.hpp"
#include "loom/experiments/study/study_distance.hpp"

namespace loom::experiments {

struct VariantSpec {
  std::string name;
  core::json set = core::json::object();  // key path -> value, applied to the scene
  bool uniform = false;                    // run the fixed-mesh baseline at size_min
};

struct SweepSpec {
  std::string key;                          // key path into the scene
  core::json values = core::json::array();  // one variant per value
};

struct StudySpec {
  std::vector<std::string> scenes;  // scene files, relative to the study file
  int frames = -1;                  // override of end_frame (-1: the scene's own)
  bool baseline = true;             // the scene as it is
  bool ablate_criteria = false;     // one variant per sizing criterion switched off
  bool compare_combine = false;     // a variant combining criteria by sum instead of maximum
  bool uniform = false;             // the uniform fixed-mesh baseline
  int repeat = 1;                   // runs of every variant (timings: medians over repeats)
  std::vector<VariantSpec> variants;
  std::vector<SweepSpec> sweeps;
  SlurmSpec slurm;  // resources for --backend slurm
  DistanceSpec distance;  // distances to a reference variant, computed when the study is summarised
  StaticRemeshSpec static_remesh;  // static remeshing of the unit square (static_remesh_study.hpp)
};

// One concrete run of a study.
struct StudyRun {
  std::string id;          // "<scene stem>__<variant>", the run's folder name
  std::string variant;     // variant name
  std::string scene_file;  // the original scene
  core::json scene;        // the variant's scene (mesh paths absolute)
  bool uniform = false;
  std::string base_variant;  // the variant before its repeat suffix ("-r2"); = variant when repeat is 1
  std::string distance_reference;   // id of the run this one is compared with ("" : none)
  std::vector<int> distance_frames;  // DistanceSpec::frames
};

template <class V>
void visit(V& v, VariantSpec& s) {
  v.field("name", s.name, "variant name (a folder name: letters, digits, _ - .)");
  v.field("set", s.set, "object of key path -> value applied to the scene");
  v.field("uniform", s.uniform, "fixed mesh at size_min instead of adaptive remeshing");
  v.check(!s.name.empty() || !V::reading, "name", "a variant needs a name");
}
template <class V>
void visit(V& v, SweepSpec& s) {
  v.field("key", s.key, "key path into the scene");
  v.field("values", s.values, "array of values, one variant each");
  v.check((!s.key.empty() && s.values.is_array() && !s.values.empty()) || !V::reading, "values",
          "a sweep needs a key and a non-empty array of values");
}
template <class V>
void visit(V& v, StudySpec& s) {
  v.field("scenes", s.scenes, "scene files relative to the study file");
  v.field("frames", s.frames, core::Range::at_least(-1), "", "end_frame override (-1: keep)");
  v.field("baseline", s.baseline, "include the scene as it is");
  v.field("ablate_criteria", s.ablate_criteria, "one variant per sizing criterion switched off");
  v.field("compare_combine", s.compare_combine, "a variant with combine = sum");
  v.field("uniform", s.uniform, "include the uniform fixed-mesh baseline");
  v.field("repeat", s.repeat, core::Range::closed(1, 100), "", "runs of every variant (timing medians)");
  v.list("variants", s.variants, "explicit variants");
  v.list("sweeps", s.sweeps, "parameter sweeps");
  v.object("slurm", s.slurm, "Slurm resources for loom study --backend slurm");
  v.object("distance", s.distance, "distances of every run to a reference variant of its scene");
  v.object("static_remesh", s.static_remesh, "static remeshing of the unit square to constant metrics");
  v.check(!s.scenes.empty() || !s.static_remesh.ratios.empty() || !V::reading, "scenes",
          "a study needs at least one scene (or a static_remesh part)");
}

StudySpec load_study(const std::string& path);

// Every run of the study, in a fixed order; each variant's scene is validated (a wrong key path
// is reported with the variant's name). `study_dir` resolves scene paths.
std::vector<StudyRun> expand_study(const StudySpec& spec, const std::string& study_dir);

struct StudyOptions {
  std::string out_dir;
  int jobs = 1;
  std::string loom_exe;  // the program that runs one scene: `loom run SCENE --out DIR`
  double poll_interval_s = 0.5;  // s: how often running processes are polled (and on_tick called)
  std::function<void()> on_tick;  // called at each poll while runs are in flight (may be empty)
};

struct StudyRunStatus {
  StudyRun run;
  bool skipped = false;  // completed in an earlier invocation
  bool restart = false;  // run again from frame 0 (it failed before, or the folder held another scene)
  int exit_code = 0;
  std::string state;  // when set, the summary's status instead of ok/failed (Slurm: "pending", "running", ...)
};

// Runs every run not already completed (DIR/runs/<id>/summary.json with status "completed" and
// the recorded scene identical), at most `jobs` at a time, each in its own `loom run` process
// with output in DIR/runs/<id>/log.txt: an interrupted or killed run is resumed from its
// checkpoint, a failed one starts again. The runs receive SIGTERM when the study process dies;
// SIGINT/SIGTERM to the study pass SIGTERM on to its runs, wait for them to stop at the end of a
// frame, and end the study with a loom::Error that says so. `progress` is called after each run
// finishes (may be empty).
std::vector<StudyRunStatus> run_study(const std::vector<StudyRun>& runs, const StudyOptions& opt,
                                      const std::function<void(const StudyRunStatus&, int done, int total)>& progress);

// Writes DIR/summary.csv and DIR/summary.md (one row per run, first column `variant`); with
// repeated variants summary.md also holds a table of medians over the repeats.
void write_study_summary(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir);

}  // namespace loom::experiments
