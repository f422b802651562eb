#pragma once
// The main() of a Google Benchmark program that prints through its own reporter (the growth
// exponents after the table): int main(int argc, char** argv) { return run_benchmarks<R>(argc, argv); }
#include <benchmark/benchmark.h>

#include "loom/core/heap.hpp"

template <class Reporter>
int run_benchmarks(int argc, char** argv) {
  loom::core::retain_freed_memory();  // as the `loom` program does (core/heap.hpp)
  benchmark::Initialize(&argc, argv);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
