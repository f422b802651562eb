#pragma once
// loom study --backend slurm | --collect | --wait: the Slurm side of `loom study` (study_slurm.cpp).
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "loom/experiments/cli.hpp"
#include "loom/experiments/study/study.hpp"

namespace loom::experiments {

// summary.csv, summary.md and the plots of a study's statuses (both backends; study.cpp).
void write_study_outputs(const std::vector<StudyRunStatus>& statuses, const std::string& out_dir, std::ostream& out);

// Handles --backend, --collect and --wait: the exit code, or nothing when the local backend is
// to run (--backend local). `loom_exe` is this program's absolute path.
std::optional<int> cmd_study_slurm(const std::string& study_file, const StudySpec& spec,
                                   const std::vector<StudyRun>& runs, const Args& args, const std::string& loom_exe,
                                   std::ostream& out, std::ostream& err);

}  // namespace loom::experiments
