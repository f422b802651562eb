// Google Benchmark: the numeric factorisation and one solve of the implicit step's matrix on
// hanging sheets of 48², 100² and 181² vertices (about the shipped scenes' sizes, the uniform
// sheet and a large mesh), by CHOLMOD's supernodal routines (one thread, serial BLAS) and by
// Loom's SupernodalCholesky on the same analysis (cholmod_numeric tree: parallel over the
// supernodal tree). Wall time, since the tree runs on several threads.
#include <benchmark/benchmark.h>

#include "bench_main.hpp"

#include <map>

#include "loom/core/sheet.hpp"
#include "loom/physics/assembly.hpp"
#include "loom/physics/cholmod_solver.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/soup_arrays.hpp"

using namespace loom;

namespace {
// The system matrix of a (cells+1)² sheet hanging from its top corners, after a few steps.
const Eigen::SparseMatrix<double>& sheet_matrix(int cells) {
  static std::map<int, Eigen::SparseMatrix<double>> cache;
  auto it = cache.find(cells);
  if (it != cache.end()) return it->second;
  core::SheetSpec spec;
  spec.nx = spec.ny = cells;
  physics::State state = physics::build_state(physics::arrays_from_soup(core::make_sheet(spec)), physics::Material{});
  const int n = state.num_vertices();
  state.pinned[n - 1] = state.pinned[n - 1 - cells] = 1;
  physics::StepInputs in;
  in.dt = 0.005;
  in.forces.gravity = Eigen::Vector3d(0, -9.8, -0.5);
  physics::Integrator integ;
  for (int k = 0; k < 3; ++k) integ.step(state, in);
  Eigen::SparseMatrix<double> A = integ.system().matrix();
  A.makeCompressed();
  return cache.emplace(cells, std::move(A)).first->second;
}

// block 3: the ordering computed on the vertex graph (IntegratorParams::cholmod_vertex_ordering).
void factorise(benchmark::State& st, bool tree, int block = 1) {
  const Eigen::SparseMatrix<double>& A = sheet_matrix(static_cast<int>(st.range(0)));
  physics::CholmodSolver solver(false, tree);
  solver.analyze(A, block);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(A.rows());
  for (auto _ : st) {
    if (solver.factorize(A) != -1) st.SkipWithError("not positive definite");
    benchmark::DoNotOptimize(solver.solve(b).data());
  }
  st.counters["rows"] = static_cast<double>(A.rows());
  st.counters["GFlop/s"] = benchmark::Counter(solver.factor_flops() * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}
// One solve with the factors (the contact iterations do a few per step).
void solve(benchmark::State& st, bool tree) {
  const Eigen::SparseMatrix<double>& A = sheet_matrix(static_cast<int>(st.range(0)));
  physics::SupernodalOptions options;
  if (st.range(1) > 0) options.min_task_flops = static_cast<double>(st.range(1));
  physics::CholmodSolver solver(false, tree, options);
  solver.analyze(A);
  if (solver.factorize(A) != -1) st.SkipWithError("not positive definite");
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(A.rows());
  for (auto _ : st) benchmark::DoNotOptimize(solver.solve(b).data());
  st.counters["rows"] = static_cast<double>(A.rows());
}
// The symbolic analysis, once per pattern (after every remesh).
void analyse(benchmark::State& st, bool tree, int block = 1) {
  const Eigen::SparseMatrix<double>& A = sheet_matrix(static_cast<int>(st.range(0)));
  physics::CholmodSolver solver(false, tree);
  for (auto _ : st) solver.analyze(A, block);
  st.counters["rows"] = static_cast<double>(A.rows());
  st.counters["GFlop"] = solver.factor_flops() * 1e-9;
}
void BM_AnalyseCholmod(benchmark::State& st) { analyse(st, false); }
void BM_AnalyseTree(benchmark::State& st) { analyse(st, true); }
void BM_FactoriseCholmod(benchmark::State& st) { factorise(st, false); }
void BM_FactoriseTree(benchmark::State& st) { factorise(st, true); }
void BM_AnalyseTreeVertex(benchmark::State& st) { analyse(st, true, 3); }
void BM_FactoriseTreeVertex(benchmark::State& st) { factorise(st, true, 3); }
void BM_SolveCholmod(benchmark::State& st) { solve(st, false); }
void BM_SolveTree(benchmark::State& st) { solve(st, true); }
}  // namespace

BENCHMARK(BM_AnalyseCholmod)->Arg(47)->Arg(99)->Arg(180)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AnalyseTree)->Arg(47)->Arg(99)->Arg(180)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FactoriseCholmod)->Arg(47)->Arg(99)->Arg(180)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FactoriseTree)->Arg(47)->Arg(99)->Arg(180)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AnalyseTreeVertex)->Arg(47)->Arg(99)->Arg(180)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FactoriseTreeVertex)->Arg(47)->Arg(99)->Arg(180)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveCholmod)->Args({47, 0})->Args({99, 0})->Args({180, 0})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveTree)->Args({47, 0})->Args({47, 2000000})->Args({47, 20000000})->Args({99, 0})->Args({99, 2000000})->Args({99, 20000000})->UseRealTime()->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) { return run_benchmarks<benchmark::ConsoleReporter>(argc, argv); }
