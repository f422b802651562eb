#pragma once
// A study file's "distance" object: every run is compared with the run of a named reference
// variant of the same scene (analysis/run_distance.hpp) when the study is summarised, giving
// columns of summary.csv / summary.md and DIR/runs/<id>/distance.json (docs/STUDIES.md).
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::experiments {

struct DistanceSpec {
  std::string reference;    // variant name ("uniform"); "" : no distances
  std::vector<int> frames;  // frames to compare (past a run's end: its last frame); empty: every shared frame
};

template <class V>
void visit(V& v, DistanceSpec& s) {
  v.field("reference", s.reference, "the variant every run of the same scene is compared with");
  v.field("frames", s.frames, "frames to compare; a frame past the end means the last frame (default: all)");
  bool frames_ok = true;
  for (int f : s.frames) frames_ok &= f >= 0;
  v.check(frames_ok || !V::reading, "frames", "frames must be non-negative");
  v.check(!s.reference.empty() || s.frames.empty() || !V::reading, "reference",
          "distance frames need a reference variant");
}

struct StudyRun;
struct StudyRunStatus;

// expand_study's step for one scene: runs[first..] are the scene's runs; each but the reference
// variant's own gets distance_reference (the reference run of the same repeat) and
// distance_frames. Throws ConfigError("distance.reference") when the scene has no such variant.
void assign_distance_references(const DistanceSpec& spec, const std::string& scene_stem, std::vector<StudyRun>& runs,
                                std::size_t first);

// The distance columns of a study summary: `headers` (speedup: the reference's median time per
// frame over the run's; hausdorff_max, mean_distance_max, then hausdorff_f<K> per requested
// frame K) and one row of cells per status, in order; empty cells
// for the reference runs themselves and for runs that could not be compared (`notes` says why).
struct StudyDistanceTable {
  std::vector<std::string> headers;
  std::vector<std::vector<std::string>> cells;
  std::vector<std::string> notes;  // "<run id>: <why>"
};

// Compares each run that has a distance reference (StudyRun::distance_reference) with it, writes
// DIR/runs/<id>/distance.json ({"reference", "frames", "requested_frames", "distance"}), and
// returns the columns. No headers when no run has a reference.
StudyDistanceTable study_distance_table(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir);

}  // namespace loom::experiments
