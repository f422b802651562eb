// `loom ccd DIR...`: runs the CCD benchmark queries and counts false negatives and positives.
#include <chrono>
#include <iomanip>
#include <ostream>

#include "loom/experiments/cli.hpp"
#include "loom/physics/collision/ccd_queries.hpp"

namespace loom::experiments {

int cmd_ccd(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  namespace col = loom::physics::collision;
  Args args(argv, {{"tolerance", true}, {"max-boxes", true}, {"exact-only", false}, {"list", false}});
  if (args.positional().empty()) {
    err << "usage: loom ccd DIR... [--tolerance T] [--max-boxes N] [--exact-only] [--list]\n";
    return 2;
  }
  col::CcdParams params;
  params.tolerance = args.get_double("tolerance", params.tolerance);
  params.max_boxes = static_cast<int>(args.get_int("max-boxes", params.max_boxes));
  params.exact_only = args.has("exact-only");
  const bool list = args.has("list");

  const auto files = col::find_query_files(args.positional());
  long queries = 0, positives = 0, true_positives = 0, false_negatives = 0, false_positives = 0, capped = 0;
  long long exact_signs = 0;
  double seconds = 0;
  for (const auto& file : files) {
    const auto batch = col::read_ccd_queries(file, col::query_kind_from_path(file));
    for (const auto& q : batch) {
      const auto start = std::chrono::steady_clock::now();
      const col::CcdResult r = col::run_query(q, params);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++queries;
      positives += q.collides;
      exact_signs += r.exact_signs;
      if (q.collides && r.hit) ++true_positives;
      if (q.collides && !r.hit) {
        ++false_negatives;
        out << "FALSE NEGATIVE " << file << ":" << q.line << "\n";
      }
      if (!q.collides && r.hit) {
        ++false_positives;
        capped += r.capped;
        if (list) out << "false positive " << file << ":" << q.line << (r.capped ? " (box cap)" : "") << "\n";
      }
    }
  }
  const double us = queries ? 1e6 * seconds / queries : 0.0;
  out << "files " << files.size() << "\n";
  out << "queries " << queries << " (ground-truth collisions " << positives << ")\n";
  out << "true positives " << true_positives << "\n";
  out << "false negatives " << false_negatives << "\n";
  out << "false positives " << false_positives << " (" << std::fixed << std::setprecision(2)
      << (queries - positives ? 100.0 * false_positives / (queries - positives) : 0.0) << "% of non-collisions; "
      << capped << " from the box cap)\n";
  out << "exact corner signs " << exact_signs << "\n";
  out << std::setprecision(3) << "time per query " << us << " us\n";
  out << "queries=" << queries << " positives=" << positives << " false_negatives=" << false_negatives
      << " false_positives=" << false_positives << " us_per_query=" << us << "\n";
  return false_negatives ? 1 : 0;
}

}  // namespace loom::experiments
