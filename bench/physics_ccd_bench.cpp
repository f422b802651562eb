// CCD over the shared benchmark queries (../shared/data/ccd-queries, Wang et al. 2021 sample):
// time per query for vertex-face, edge-edge and all queries, filtered and exact-only.
// Run with --benchmark_repetitions=5 --benchmark_report_aggregates_only=true for medians.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "loom/physics/collision/ccd_queries.hpp"
#include "loom/physics/collision/impacts.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"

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

// A flat n x n sheet of side 1 m (the degenerate case of cloth at rest: every pair coplanar)
// moving by up to `motion` m per step, deterministic pseudo-random.
struct FlatSheet {
  Eigen::MatrixXi faces;
  Eigen::MatrixXd x0, x1;
};
FlatSheet flat_sheet(int n, double motion) {
  FlatSheet s;
  s.x0.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.x0.row(j * (n + 1) + i) << double(i) / n, double(j) / n, 0.0;
  s.x1 = s.x0;
  std::uint64_t state = 12345;
  auto next = [&] {  // xorshift, in [-1, 1)
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return double(state >> 11) / double(1ull << 52) - 1.0;
  };
  for (int v = 0; v < s.x1.rows(); ++v) s.x1.row(v) += motion * Eigen::RowVector3d(next(), next(), next());
  s.faces.resize(2 * n * n, 3);
  int f = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, e = c + 1;
      s.faces.row(f++) << a, b, e;
      s.faces.row(f++) << a, e, c;
    }
  return s;
}

// Broad phase + CCD over one step of a 40 x 40 sheet (3200 faces): rest (coplanar, no motion)
// and a small motion (1 mm) per step.
void BM_SelfImpactsFlatSheet(benchmark::State& state) {
  const FlatSheet s = flat_sheet(40, state.range(0) * 1e-3);
  loom::physics::collision::SweptMesh mesh(s.faces, int(s.x0.rows()));
  std::size_t impacts = 0;
  for (auto _ : state) impacts = loom::physics::collision::self_impacts(mesh, s.x0, s.x1).size();
  state.counters["impacts"] = double(impacts);
}

// Proximity pairs (2 x 5 mm) and exact self-intersection count of the same sheet.
void BM_SelfProximityFlatSheet(benchmark::State& state) {
  const FlatSheet s = flat_sheet(40, 1e-3);
  loom::physics::collision::SweptMesh mesh(s.faces, int(s.x0.rows()));
  std::size_t pairs = 0;
  for (auto _ : state) pairs = loom::physics::collision::self_proximity(mesh, s.x1, 0.01).size();
  state.counters["pairs"] = double(pairs);
}
void BM_SelfIntersectionsFlatSheet(benchmark::State& state) {
  const FlatSheet s = flat_sheet(40, 1e-3);
  loom::physics::collision::SweptMesh mesh(s.faces, int(s.x0.rows()));
  std::size_t pairs = 0;
  for (auto _ : state) pairs = loom::physics::collision::self_intersecting_face_pairs(mesh, s.x1).size();
  state.counters["intersecting"] = double(pairs);
}

}  // namespace

BENCHMARK(BM_SelfImpactsFlatSheet)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SelfProximityFlatSheet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SelfIntersectionsFlatSheet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdVertexFace)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdEdgeEdge)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdAll)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CcdAllExactOnly)->Unit(benchmark::kMillisecond)->Iterations(1);

BENCHMARK_MAIN();
