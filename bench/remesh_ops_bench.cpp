// Remeshing a 100k-face sheet after its sizing field changes (METHOD.md §3): time against the
// number of operations performed. The field changes in the part u_x < f of the sheet; f sets
// how many operations the remesh needs. Counters: ops (splits + flips + collapses), each kind,
// ops_per_s (CPU-time rate), faces_after. Run: build-NAME/bin/remesh_ops_bench
#include <benchmark/benchmark.h>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/remesher.hpp"

using namespace loom;

namespace {

constexpr int kCells = 224;  // 224 x 224 cells x 2 = 100352 faces
constexpr double kSpacing = 1.0 / kCells;
constexpr double kBaseSize = 1.5 * kSpacing;  // every sheet edge valid, no collapse legal

const core::ClothMesh& base_mesh() {
  static const core::ClothMesh mesh = [] {
    core::SheetSpec s;
    s.nx = s.ny = kCells;
    core::ClothMesh m = core::build_cloth_mesh(core::make_sheet(s));
    remesh::remesh_static(m, remesh::RemeshParams{}, remesh::uniform_metric(kBaseSize));
    return m;
  }();
  return mesh;
}

// The field inside u_x < f for each variant: 0 refine (size halved, splits), 1 anisotropic
// (3:1 at 30°, splits and flips), 2 coarsen (size × 2.5, collapses and flips).
remesh::Tensor2 region_tensor(int variant) {
  if (variant == 0) return remesh::Tensor2::Identity() * (4 / (kBaseSize * kBaseSize));
  if (variant == 1) return remesh::anisotropic_metric(kBaseSize, kBaseSize / 3, 30)(Eigen::Vector2d::Zero());
  return remesh::Tensor2::Identity() / (6.25 * kBaseSize * kBaseSize);
}

void BM_RemeshAfterSizingChange(benchmark::State& state) {
  const double fraction = state.range(0) / 64.0;
  const remesh::Tensor2 inside = region_tensor(static_cast<int>(state.range(1)));
  const remesh::Tensor2 outside = remesh::Tensor2::Identity() / (kBaseSize * kBaseSize);
  const remesh::MetricField field = [=](const Eigen::Vector2d& u) { return u.x() < fraction ? inside : outside; };
  remesh::RemeshStats last;
  long faces = 0;
  for (auto _ : state) {
    state.PauseTiming();
    core::ClothMesh m = base_mesh();
    state.ResumeTiming();
    last = remesh::remesh_static(m, remesh::RemeshParams{}, field);
    benchmark::DoNotOptimize(last);
    faces = static_cast<long>(m.num_faces());
  }
  state.counters["ops"] = static_cast<double>(last.operations());
  state.counters["splits"] = static_cast<double>(last.splits);
  state.counters["flips"] = static_cast<double>(last.flips);
  state.counters["collapses"] = static_cast<double>(last.collapses);
  state.counters["faces_after"] = static_cast<double>(faces);
  state.counters["ops_per_s"] =
      benchmark::Counter(static_cast<double>(last.operations()) * state.iterations(), benchmark::Counter::kIsRate);
}

}  // namespace

// Args: {region width in 64ths of the sheet, variant}.
BENCHMARK(BM_RemeshAfterSizingChange)
    ->ArgsProduct({{4, 8, 16, 32, 64}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

BENCHMARK_MAIN();
