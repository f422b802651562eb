#!/usr/bin/env bash
# ./run bench: every Google Benchmark program, 5 repetitions, medians and spreads reported.
# Usage: bench.sh BUILD_DIR [benchmark filter]
set -euo pipefail
build="$1"; shift || true
filter="${1:-.}"
for exe in "$build"/bin/*_bench; do
  echo "== $(basename "$exe")"
  "$exe" --benchmark_filter="$filter" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
done
