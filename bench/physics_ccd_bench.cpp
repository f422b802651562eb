// CCD over the shared benchmark queries (../shared/data/ccd-queries, Wang et al. 2021 sample):
// time per query for vertex-face, edge-edge and all queries, filtered and exact-only.
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "loom/physics/collision/ccd_queries.hpp"

namespace fs = std::filesystem;
namespace col = loom::physics::collision;

namespace {

// LOOM_SHARED_DIR, else ../shared beside the checkout this file is in; "" when absent.
std::string queries_dir() {
  if (const char* env = std::getenv("LOOM_SHARED_DIR")) return std::string(env) + "/data/ccd-queries";
  const fs::path p = fs::path(__FILE__).parent_path().parent_path().parent_path() / "shared" / "data" / "ccd-queries";
  return fs::exists(p) ? p.string() : "";
}

const std::vector<col::CcdQuery>& all_queries() {
  static const std::vector<col::CcdQuery> queries = [] {
    std::vector<col::CcdQuery> q;
    const std::string dir = queries_dir();
    if (dir.empty() || !fs::exists(dir)) return q;
    for (const auto& f : col::find_query_files({dir})) {
      const auto batch = col::read_ccd_queries(f, col::query_kind_from_path(f));
      q.insert(q.end(), batch.begin(), batch.end());
    }
    return q;
  }();
  return queries;
}

// kind: 0 vertex-face, 1 edge-edge, 2 all.
void run(benchmark::State& state, int kind, bool exact_only) {
  std::vector<col::CcdQuery> queries;
  for (const auto& q : all_queries())
    if (kind == 2 || (kind == 0) == (q.kind == col::QueryKind::VertexFace)) queries.push_back(q);
  if (queries.empty()) {
    state.SkipWithError("../shared/data/ccd-queries not present (set LOOM_SHARED_DIR)");
    return;
  }
  col::CcdParams params;
  params.exact_only = exact_only;
  long hits = 0;
  for (auto _ : state)
    for (const auto& q : queries) {
      const auto r = col::run_query(q, params);
      hits += r.hit;
      benchmark::DoNotOptimize(r.toi);
    }
  state.counters["queries"] = static_cast<double>(queries.size());
  // CPU time per query (an inverted rate prints as a time, e.g. "11.1us").
  state.counters["time_per_query"] = benchmark::Counter(static_cast<double>(queries.size()) * state.iterations(),
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["hit_fraction"] = static_cast<double>(hits) / (static_cast<double>(queries.size()) * state.iterations());
}

void BM_CcdVertexFace(benchmark::State& s) { run(s, 0, false); }
void BM_CcdEdgeEdge(benchmark::State& s) { run(s, 1, false); }
void BM_CcdAll(benchmark::State& s) { run(s, 2, false); }
void BM_CcdAllExactOnly(benchmark::State& s) { run(s, 2, true); }

}  // namespace

BENCHMARK(BM_CcdVertexFace)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdEdgeEdge)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdAll)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdAllExactOnly)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
