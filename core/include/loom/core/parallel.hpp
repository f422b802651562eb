#pragma once
// Deterministic parallel loops (oneTBB underneath, not in this header; CGAL-free).
//
// An index range [0, n) is cut into FIXED chunks [k c, min((k + 1) c, n)) of `chunk` indices;
// the boundaries depend on n and c only, never on the number of threads or on scheduling. Each
// chunk runs in index order on one thread; chunks run in parallel. Whatever a loop produces goes
// to per-index slots (parallel_for) or to one buffer per chunk, concatenated in chunk order
// (parallel_collect), and per-chunk partial results are combined serially in chunk order
// (parallel_reduce_ordered). So every result is bit-identical for any thread count, including
// one: there is no floating-point reduction whose order depends on scheduling.
//
// Exceptions: a chunk stops at the first exception its body throws; after all chunks have run,
// the exception of the lowest such chunk is rethrown. That is the exception of the lowest
// failing index, the one a serial loop would have thrown.
//
// The number of threads is the application's choice (tbb::global_control in the command line);
// library code never sets it.
#include <algorithm>
#include <cstddef>
#include <functional>
#include <iterator>
#include <utility>
#include <vector>

namespace loom::core {

// Default indices per chunk: small enough to balance two to a few dozen threads on the loops
// of a step (thousands to hundreds of thousands of elements), large enough that scheduling costs
// nothing next to an element's work. Loops whose elements are very uneven pass a smaller one.
inline constexpr std::size_t kParallelChunk = 256;

// Number of chunks of [0, n) with `chunk` indices each (the last may be shorter); chunk >= 1.
inline std::size_t chunk_count(std::size_t n, std::size_t chunk) { return (n + chunk - 1) / chunk; }

// Runs body(k) for k = 0..chunks-1, in parallel (serially when there is one chunk), with the
// exception rule above. The building block of the loops below.
void run_chunks(std::size_t chunks, const std::function<void(std::size_t)>& body);

// The largest number of threads loops may use now (oneTBB's current limit: all cores unless
// the application set tbb::global_control).
int max_threads();

// f(i) for every i in [0, n); f must write only to what index i owns.
template <class F>
void parallel_for(std::size_t n, F&& f, std::size_t chunk = kParallelChunk) {
  if (chunk == 0) chunk = 1;
  run_chunks(chunk_count(n, chunk), [&](std::size_t k) {
    const std::size_t end = std::min(n, (k + 1) * chunk);
    for (std::size_t i = k * chunk; i < end; ++i) f(i);
  });
}

// f(i, out) for every i in [0, n), each appending what index i yields to `out` (a buffer of its
// chunk); returns the buffers concatenated in chunk order: the same sequence as a serial loop
// appending to one vector.
template <class T, class F>
std::vector<T> parallel_collect(std::size_t n, F&& f, std::size_t chunk = kParallelChunk) {
  if (chunk == 0) chunk = 1;
  const std::size_t chunks = chunk_count(n, chunk);
  std::vector<std::vector<T>> buffers(chunks);
  run_chunks(chunks, [&](std::size_t k) {
    const std::size_t end = std::min(n, (k + 1) * chunk);
    std::vector<T>& out = buffers[k];
    for (std::size_t i = k * chunk; i < end; ++i) f(i, out);
  });
  if (chunks == 1) return std::move(buffers[0]);
  std::size_t total = 0;
  for (const auto& b : buffers) total += b.size();
  std::vector<T> out;
  out.reserve(total);
  for (auto& b : buffers) out.insert(out.end(), std::make_move_iterator(b.begin()), std::make_move_iterator(b.end()));
  return out;
}

// Ordered reduction: each chunk folds its indices in order, acc = fold(acc, i) from `identity`;
// the chunk results are then combined serially in chunk order, r = combine(r, chunk result),
// starting from `identity`. The result depends on n and `chunk` only, never on the threads.
template <class T, class Fold, class Combine>
T parallel_reduce_ordered(std::size_t n, const T& identity, Fold&& fold, Combine&& combine,
                          std::size_t chunk = kParallelChunk) {
  if (chunk == 0) chunk = 1;
  const std::size_t chunks = chunk_count(n, chunk);
  std::vector<T> partial(chunks, identity);
  run_chunks(chunks, [&](std::size_t k) {
    const std::size_t end = std::min(n, (k + 1) * chunk);
    T acc = identity;
    for (std::size_t i = k * chunk; i < end; ++i) acc = fold(std::move(acc), i);
    partial[k] = std::move(acc);
  });
  T r = identity;
  for (auto& p : partial) r = combine(std::move(r), std::move(p));
  return r;
}

}  // namespace loom::core
