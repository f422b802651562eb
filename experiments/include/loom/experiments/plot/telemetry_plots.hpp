#pragma once
// Plots of run telemetry (DIR/telemetry.jsonl, one JSON object per frame): faces over time and
// time per frame (with the phases of a single run). Used by `loom render` and `loom study`.
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/experiments/plot/plot.hpp"

namespace loom::experiments::plot {

// Telemetry records: one JSON object per line (study/run_summary.hpp; ParseError with the line).
using experiments::read_telemetry;

// (row[x_key], row[y_key]) for every row where both are numbers, in file order.
Series telemetry_series(const std::vector<core::json>& rows, const std::string& x_key, const std::string& y_key,
                        std::string name);
// (row[x_key], row["phases"][phase]) likewise.
Series phase_series(const std::vector<core::json>& rows, const std::string& x_key, const std::string& phase,
                    std::string name);
// The numbers at a dotted key path ("faces", "phases.physics", "quality.aspect_p50") of every
// row that has a number there, in file order (for histograms and summaries).
std::vector<double> telemetry_values(const std::vector<core::json>& rows, const std::string& key_path);
// Phase names present in any row's "phases", in first-seen order.
std::vector<std::string> phase_names(const std::vector<core::json>& rows);

struct NamedRun {
  std::string name;
  std::vector<core::json> rows;
};

// Faces against simulated time, one series per run.
Image faces_over_time_plot(const std::vector<NamedRun>& runs, PlotStyle style = {});
// Wall seconds per frame against frame, one series per run; a single run also shows its phases.
Image time_per_frame_plot(const std::vector<NamedRun>& runs, PlotStyle style = {});

}  // namespace loom::experiments::plot
