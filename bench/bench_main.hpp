#pragma once
// The main() of a Google Benchmark program that prints through its own reporter (the growth
// exponents after the table): int main(int argc, char** argv) { return run_benchmarks<R>(argc, argv); }
#include <benchmark/benchmark.h>

template <class Reporter>
int run_benchmarks(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
