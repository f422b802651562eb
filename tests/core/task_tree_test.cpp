// core::TaskTree: on random forests, with 1-3 threads and task weights that group everything,
// nothing or some of the subtrees, run_up visits every node once and after all its children,
// run_down after its parent; a failed node's dependants are skipped and the lowest failed node
// is returned; the lowest throwing node's exception is rethrown; bad trees are refused by node.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "loom/core/errors.hpp"
#include "loom/core/task_tree.hpp"
#include "test_support.hpp"

namespace core = loom::core;

namespace {
// A random forest on n nodes: each node's parent is above it (or -1, about one in eight).
std::vector<int> random_forest(int n, std::mt19937_64& rng) {
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  for (int k = 0; k + 1 < n; ++k) {
    std::uniform_int_distribution<int> up(k + 1, std::min(n - 1, k + 1 + static_cast<int>(rng() % 20)));
    if (rng() % 8 != 0) parent[static_cast<std::size_t>(k)] = up(rng);
  }
  return parent;
}
const int kThreads[] = {1, 2, 3};
const double kMinWeight[] = {0.0, 5.0, 40.0, 1e9};
}  // namespace

TEST(TaskTree, VisitsEveryNodeOnceAfterItsChildrenOrItsParent) {
  const auto seed = loom::test::test_seed(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (int n : {0, 1, 2, 50, 3000}) {
    const std::vector<int> parent = random_forest(n, rng);
    std::vector<double> weight(static_cast<std::size_t>(n));
    for (double& w : weight) w = static_cast<double>(rng() % 4);
    for (double min_weight : kMinWeight) {
      const core::TaskTree tree(parent, weight, min_weight);
      ASSERT_LE(tree.tasks(), n);
      if (min_weight == 0.0) {
        EXPECT_EQ(tree.tasks(), n);  // every node its own task
      }
      for (int threads : kThreads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        const std::string at = "n " + std::to_string(n) + " min " + std::to_string(min_weight) + " threads " +
                               std::to_string(threads);
        // up: every child of a node has returned before the node starts
        std::vector<std::atomic<int>> done(static_cast<std::size_t>(n));
        std::vector<std::atomic<int>> children_done(static_cast<std::size_t>(n));
        std::vector<int> children(static_cast<std::size_t>(n), 0);
        for (int k = 0; k < n; ++k)
          if (parent[k] >= 0) ++children[parent[k]];
        const int up = tree.run_up([&](int k) {
          EXPECT_EQ(children_done[k].load(), children[k]) << at << " node " << k;
          if (parent[k] >= 0) children_done[parent[k]].fetch_add(1);
          done[k].fetch_add(1);
          return true;
        });
        EXPECT_EQ(up, -1) << at;
        for (int k = 0; k < n; ++k) EXPECT_EQ(done[k].load(), 1) << at << " node " << k;
        // down: a node's depth is its parent's + 1
        std::vector<int> depth(static_cast<std::size_t>(n), -1);
        const int down = tree.run_down([&](int k) {
          const int p = parent[k];
          if (p >= 0) {
            EXPECT_GE(depth[p], 0) << at << " node " << k << " before its parent";
          }
          depth[k] = p >= 0 ? depth[p] + 1 : 0;
          return true;
        });
        EXPECT_EQ(down, -1) << at;
        for (int k = 0; k < n; ++k) {
          int d = 0;
          for (int p = parent[k]; p >= 0; p = parent[p]) ++d;
          EXPECT_EQ(depth[k], d) << at << " node " << k;
        }
      }
    }
  }
}

TEST(TaskTree, SkipsTheDependantsOfAFailedNodeAndReturnsTheLowestFailure) {
  const auto seed = loom::test::test_seed(32);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const int n = 2000;
  const std::vector<int> parent = random_forest(n, rng);
  const std::vector<double> weight(static_cast<std::size_t>(n), 1.0);
  std::vector<char> fails(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < 12; ++k) fails[rng() % n] = 1;
  // the expected set: a node runs when no descendant failed (up) / no ancestor failed (down)
  std::vector<char> blocked_up(static_cast<std::size_t>(n), 0), blocked_down(static_cast<std::size_t>(n), 0);
  int lowest_up = -1;
  for (int k = 0; k < n; ++k) {
    if (!blocked_up[k] && fails[k] && lowest_up < 0) lowest_up = k;
    if ((blocked_up[k] || fails[k]) && parent[k] >= 0) blocked_up[parent[k]] = 1;
  }
  int lowest_down = n;
  for (int k = n - 1; k >= 0; --k) {
    const int p = parent[k];
    blocked_down[k] = p >= 0 && (blocked_down[p] || fails[p]);
    if (!blocked_down[k] && fails[k]) lowest_down = std::min(lowest_down, k);
  }
  ASSERT_GE(lowest_up, 0);
  ASSERT_LT(lowest_down, n);  // some failing node runs either way: roots always run
  for (double min_weight : kMinWeight)
    for (int threads : kThreads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      const core::TaskTree tree(parent, weight, min_weight);
      std::vector<char> ran(static_cast<std::size_t>(n), 0);
      EXPECT_EQ(tree.run_up([&](int k) { return ran[k] = 1, !fails[k]; }), lowest_up);
      for (int k = 0; k < n; ++k) EXPECT_EQ(ran[k], !blocked_up[k]) << "up node " << k;
      ran.assign(static_cast<std::size_t>(n), 0);
      EXPECT_EQ(tree.run_down([&](int k) { return ran[k] = 1, !fails[k]; }), lowest_down);
      for (int k = 0; k < n; ++k) EXPECT_EQ(ran[k], !blocked_down[k]) << "down node " << k;
      // exceptions: the lowest thrower's is rethrown, in either direction
      auto throwing = [&](int k) {
        if (fails[k]) throw std::runtime_error("node " + std::to_string(k));
        return true;
      };
      auto expect_rethrown = [&](int (core::TaskTree::*run)(const std::function<bool(int)>&) const, int lowest) {
        try {
          (tree.*run)(throwing);
          ADD_FAILURE() << "nothing rethrown";
        } catch (const std::runtime_error& e) {
          EXPECT_EQ(std::string(e.what()), "node " + std::to_string(lowest));
        }
      };
      expect_rethrown(&core::TaskTree::run_up, lowest_up);
      expect_rethrown(&core::TaskTree::run_down, lowest_down);
    }
}

TEST(TaskTree, RefusesAParentBelowItsChildAndBadWeightsNamingTheNode) {
  auto refuses = [](std::vector<int> parent, std::vector<double> weight, const std::string& part) {
    try {
      core::TaskTree tree(std::move(parent), weight, 1.0);
      ADD_FAILURE() << "accepted; expected an error naming \"" << part << "\"";
    } catch (const loom::Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  refuses({1, 0}, {1, 1}, "node 1 has parent 0");
  refuses({2, 2, 3}, {1, 1, 1}, "node 2 has parent 3");
  refuses({1, 1}, {1, 1}, "node 1 has parent 1");
  refuses({1, -1}, {1, -2}, "node 1 has weight");
  refuses({1, -1}, {1, std::nan("")}, "node 1 has weight");
  refuses({1, -1}, {1}, "1 weights for 2 nodes");
}
