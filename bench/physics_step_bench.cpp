// Google Benchmark: force + Hessian assembly and one full implicit step (METHOD.md §4) on
// hanging sheets of about 1k, 5k, 10k and 100k vertices (CHOLMOD supernodal, Eigen's simplicial
// LDLT, CG with three preconditioners), with the growth exponent of the time per
// call (CPU time: the machine is shared) between sizes, log(t2/t1) / log(n2/n1) (1 = linear),
// printed after the table. BM_StepMultigrid is CG with the smoothed-aggregation multigrid
// preconditioner (physics/multigrid.hpp); it has a mid size too, 181² = 32761 vertices.
#include <benchmark/benchmark.h>

#include "bench_main.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "loom/core/sheet.hpp"
#include "loom/physics/assembly.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/multigrid.hpp"
#include "loom/physics/soup_arrays.hpp"

using namespace loom;

namespace {
// A 1 m sheet of (cells+1)² vertices hanging from its two top corners, stepped a few times so
// that it is deformed (indefinite element Hessians get projected as in a real run).
struct HangingSheet {
  physics::State state;
  physics::StepInputs inputs;
  explicit HangingSheet(int cells) {
    core::SheetSpec spec;
    spec.nx = spec.ny = cells;
    physics::Material mat;
    mat.damping = 0.001;
    state = physics::build_state(physics::arrays_from_soup(core::make_sheet(spec)), mat);
    const int n = state.num_vertices();
    state.pinned[n - 1] = state.pinned[n - 1 - cells] = 1;  // top corners
    inputs.dt = 0.005;
    inputs.forces.gravity = Eigen::Vector3d(0, -9.8, -0.5);
  }
};

HangingSheet& sheet(int cells) {
  static std::map<int, HangingSheet> cache;
  auto it = cache.find(cells);
  if (it == cache.end()) {
    it = cache.emplace(cells, HangingSheet(cells)).first;
    physics::Integrator warm;
    for (int k = 0; k < 3; ++k) warm.step(it->second.state, it->second.inputs);
  }
  return it->second;
}

void BM_Assembly(benchmark::State& st) {
  HangingSheet& hs = sheet(static_cast<int>(st.range(0)));
  physics::SystemMatrix matrix;
  physics::AssemblyOptions opt;
  opt.mass_scale = 1.0;
  opt.elastic_scale = opt.handle_scale = 2.5e-5;
  opt.elastic_hv_scale = 0.005;
  physics::AssemblyResult res;
  physics::assemble(hs.state, hs.inputs.forces, opt, &matrix, res);  // pattern built outside the loop
  for (auto _ : st) {
    physics::assemble(hs.state, hs.inputs.forces, opt, &matrix, res);
    benchmark::DoNotOptimize(res.force.data());
  }
  st.counters["vertices"] = hs.state.num_vertices();
  st.counters["nnz"] = static_cast<double>(matrix.matrix().nonZeros());
}

void step_benchmark(benchmark::State& st, physics::LinearSolver solver,
                    physics::CgPreconditioner pre = physics::CgPreconditioner::IncompleteCholesky) {
  HangingSheet& hs = sheet(static_cast<int>(st.range(0)));
  physics::IntegratorParams ip;
  ip.linear_solver = solver;
  ip.cg_preconditioner = pre;
  ip.cg_tolerance = 1e-6;
  ip.cg_max_iterations = 10000;
  physics::Integrator integ(ip);
  physics::State s = hs.state;
  integ.step(s, hs.inputs);  // pattern + symbolic analysis outside the loop
  double iterations = 0;
  for (auto _ : st) {
    physics::StepReport r = integ.step(s, hs.inputs);
    iterations += r.linear_iterations;
  }
  st.counters["vertices"] = s.num_vertices();
  st.counters["cg_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
void BM_StepCholmod(benchmark::State& st) { step_benchmark(st, physics::LinearSolver::Cholmod); }
void BM_StepCholesky(benchmark::State& st) { step_benchmark(st, physics::LinearSolver::Cholesky); }
void BM_StepCG(benchmark::State& st) { step_benchmark(st, physics::LinearSolver::ConjugateGradient); }
void BM_StepCGJacobi(benchmark::State& st) {
  step_benchmark(st, physics::LinearSolver::ConjugateGradient, physics::CgPreconditioner::Diagonal);
}
void BM_StepMultigrid(benchmark::State& st) {
  step_benchmark(st, physics::LinearSolver::ConjugateGradient, physics::CgPreconditioner::Multigrid);
}

// The multigrid hierarchy's setup (aggregation, prolongators, Galerkin patterns), paid once per
// sparsity pattern, i.e. after every remesh; the steps above exclude it like Cholesky's analysis.
void BM_MultigridSetup(benchmark::State& st) {
  HangingSheet& hs = sheet(static_cast<int>(st.range(0)));
  physics::Integrator integ;
  physics::State s = hs.state;
  integ.step(s, hs.inputs);
  const Eigen::SparseMatrix<double>& A = integ.system().matrix();
  physics::Multigrid mg;
  for (auto _ : st) {
    mg.setup(A, s.x);
    benchmark::DoNotOptimize(mg.num_levels());
  }
  st.counters["vertices"] = s.num_vertices();
  st.counters["levels"] = mg.num_levels();
  st.counters["operator_complexity"] = mg.operator_complexity();
}

// 32² = 1024, 100² = 10000, 316² = 99856 vertices
BENCHMARK(BM_Assembly)->Arg(31)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepCholmod)->Arg(31)->Arg(70)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepCholesky)->Arg(31)->Arg(70)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepCG)->Arg(31)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepCGJacobi)->Arg(31)->Arg(99)->Arg(315)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepMultigrid)->Arg(31)->Arg(70)->Arg(99)->Arg(180)->Arg(315)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MultigridSetup)->Arg(31)->Arg(99)->Arg(180)->Unit(benchmark::kMillisecond);

// Console output plus the growth exponents between consecutive sizes of each benchmark.
class GrowthReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      std::string name = r.benchmark_name();
      std::string family = name.substr(0, name.find('/'));
      auto v = r.counters.find("vertices");
      if (v != r.counters.end()) points_[family].push_back({v->second.value, r.GetAdjustedCPUTime()});
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\ngrowth exponents of CPU time, log(t2/t1)/log(n2/n1) (1 = linear):\n");
    // consecutive sizes, then (when a family has more than two sizes) its second size to its
    // largest, i.e. 10k -> 100k vertices, the target
    for (const auto& [family, pts] : points_) {
      auto print = [&, f = family](const std::pair<double, double>& a, const std::pair<double, double>& b) {
        std::printf("  %-18s %7.0f -> %7.0f vertices: %.3f\n", f.c_str(), a.first, b.first,
                    std::log(b.second / a.second) / std::log(b.first / a.first));
      };
      for (std::size_t k = 1; k < pts.size(); ++k) print(pts[k - 1], pts[k]);
      if (pts.size() > 3) print(pts[1], pts.back());
    }
  }

 private:
  std::map<std::string, std::vector<std::pair<double, double>>> points_;
};
}  // namespace

int main(int argc, char** argv) { return run_benchmarks<GrowthReporter>(argc, argv); }
