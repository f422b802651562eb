#pragma once
// A run's totals, computed from DIR/telemetry.jsonl and written to DIR/summary.json:
// frames, wall_s, faces_mean, faces_max, vertices_mean, vertices_max, s_per_frame_median,
// phase_shares (share of the summed phase times), penetrations_total and penetrations_max,
// invariants_ok (all frames), splits/flips/collapses totals, max_stretch_max and
// max_stretch_p99_max (the worst frame), impacts_total and impacts_max, proximity_pairs_max, and
// quality medians over frames when telemetry has them.
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::experiments {

// The median of a sample (mean of the two middle values for an even count; 0 when empty).
double median(std::vector<double> values);

// Reads telemetry.jsonl (one JSON object per line). Throws ParseError with file and line.
std::vector<core::json> read_telemetry(const std::string& path);

// The summary of telemetry records (frame 0, the initial state, counts for sizes but not time).
core::json summarize_telemetry(const std::vector<core::json>& records);

// Computes and writes RUN_DIR/summary.json atomically; returns it. `status` is "completed", or
// "failed" with `error` the failure's message when one is given, or "interrupted" (a signal
// stopped the run; `loom run --resume` continues it) when `interrupted` is set; `completed` is
// true for "completed" only. The members of `process` (the run's own measurements, e.g.
// peak_rss_mib and cpu_utilisation) are added as they are.
core::json write_run_summary(const std::string& run_dir, const std::string& failure = "",
                             const core::json& process = core::json::object(), bool interrupted = false);

// Whether a summary (from load_run_summary) is of a run that ended: completed or failed, not
// interrupted, killed or still running.
bool run_ended(const core::json& summary);

// RUN_DIR/summary.json, or the summary computed from telemetry when the file is absent.
core::json load_run_summary(const std::string& run_dir);

// Quality figures a summary carries (key path inside a telemetry record -> summary key).
struct QualityKey {
  const char* record_path;
  const char* summary_key;
};
const std::vector<QualityKey>& quality_keys();

}  // namespace loom::experiments
