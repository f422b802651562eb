// The deterministic parallel loops (core/parallel.hpp): parallel_for, parallel_collect and
// parallel_reduce_ordered give exactly what a serial loop gives, for random sizes including 0
// and 1, several chunk sizes and 1, 2 and 3 threads; the lowest failing index's exception is
// the one rethrown.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "loom/core/parallel.hpp"
#include "test_support.hpp"

namespace core = loom::core;

namespace {

// Per-index work whose cost and output length vary (0..3 items), like candidate pairs.
double value(std::size_t i) { return std::sin(0.37 * static_cast<double>(i)) * 1e3 + 1.0 / (1.0 + i); }
int items(std::size_t i) { return static_cast<int>((i * 2654435761u) % 4); }

std::vector<std::size_t> test_sizes(std::mt19937_64& rng) {
  std::vector<std::size_t> sizes = {0, 1, 2, 255, 256, 257};
  std::uniform_int_distribution<std::size_t> d(0, 20000);
  for (int k = 0; k < 8; ++k) sizes.push_back(d(rng));
  return sizes;
}

const std::size_t kChunks[] = {1, 7, 64, core::kParallelChunk};
const int kThreads[] = {1, 2, 3};

}  // namespace

TEST(Parallel, ForWritesEverySlotAsASerialLoop) {
  const std::uint64_t seed = loom::test::test_seed(12);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  for (std::size_t n : test_sizes(rng)) {
    std::vector<double> serial(n);
    for (std::size_t i = 0; i < n; ++i) serial[i] = value(i);
    for (std::size_t chunk : kChunks)
      for (int threads : kThreads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        std::vector<double> par(n, -1.0);
        core::parallel_for(n, [&](std::size_t i) { par[i] = value(i); }, chunk);
        EXPECT_EQ(par, serial) << "n " << n << " chunk " << chunk << " threads " << threads;
      }
  }
}

TEST(Parallel, CollectConcatenatesInIndexOrder) {
  const std::uint64_t seed = loom::test::test_seed(13);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  for (std::size_t n : test_sizes(rng)) {
    std::vector<std::pair<std::size_t, int>> serial;
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < items(i); ++k) serial.push_back({i, k});
    for (std::size_t chunk : kChunks)
      for (int threads : kThreads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const auto par = core::parallel_collect<std::pair<std::size_t, int>>(
            n,
            [&](std::size_t i, std::vector<std::pair<std::size_t, int>>& out) {
              for (int k = 0; k < items(i); ++k) out.push_back({i, k});
            },
            chunk);
        EXPECT_EQ(par, serial) << "n " << n << " chunk " << chunk << " threads " << threads;
      }
  }
}

TEST(Parallel, OrderedReductionIsBitIdenticalForAnyThreadCount) {
  const std::uint64_t seed = loom::test::test_seed(14);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  for (std::size_t n : test_sizes(rng)) {
    for (std::size_t chunk : kChunks) {
      // The serial equivalent: fold each chunk in order, then add the chunk sums in order.
      double expected = 0.0;
      for (std::size_t k = 0; k < core::chunk_count(n, chunk); ++k) {
        double acc = 0.0;
        for (std::size_t i = k * chunk; i < std::min(n, (k + 1) * chunk); ++i) acc += value(i);
        expected += acc;
      }
      for (int threads : kThreads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const double sum = core::parallel_reduce_ordered(
            n, 0.0, [](double acc, std::size_t i) { return acc + value(i); },
            [](double a, double b) { return a + b; }, chunk);
        // Bitwise: the same sums in the same order, not merely close.
        EXPECT_EQ(sum, expected) << "n " << n << " chunk " << chunk << " threads " << threads;
      }
    }
  }
}

TEST(Parallel, RethrowsTheLowestFailingIndex) {
  for (int threads : kThreads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<int> done(5000, 0);
    try {
      core::parallel_for(
          done.size(),
          [&](std::size_t i) {
            if (i == 777 || i == 778 || i == 4000) throw std::runtime_error("index " + std::to_string(i));
            done[i] = 1;
          },
          64);
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "index 777") << threads << " threads";
    }
    // A chunk stops at its first failure; the other chunks ran to completion.
    EXPECT_EQ(done[776], 1);
    EXPECT_EQ(done[779], 0);
    EXPECT_EQ(done[4999], 1);
  }
}

TEST(Parallel, MaxThreadsFollowsTheGlobalLimit) {
  const int all = core::max_threads();
  EXPECT_GE(all, 1);
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    EXPECT_EQ(core::max_threads(), 1);
  }
  EXPECT_EQ(core::max_threads(), all);
}
