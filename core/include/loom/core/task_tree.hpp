#pragma once
// Parallel runs over a forest in dependency order (oneTBB underneath, not in this header;
// CGAL-free). Built for elimination trees: node k's parent is above it (parent[k] > k) or -1.
//
// run_up(body) calls body(k) for every node after it has returned for all k's children (a
// factorisation, a forward substitution); run_down(body) calls it after it has returned for k's
// parent (a backward substitution). Independent subtrees run in parallel. Nodes whose whole
// subtree weighs less than `min_task_weight` are not scheduled one by one: the subtree is one
// task, run in index order (up) or reverse index order (down) on one thread.
//
// Results do not depend on the threads or the scheduling as long as body(k) writes only what node
// k owns and reads only what k's descendants (up) or ancestors (down) wrote: every node then does
// the same arithmetic in the same order, whatever thread runs it.
//
// Failure: body(k) returns false (or throws) to say that node k failed; the nodes that depend on
// it (its ancestors for run_up, its descendants for run_down) are then not run, and the run
// returns the lowest failed node, or -1. An exception is rethrown after all other nodes have run:
// the one of the lowest node that threw.
#include <functional>
#include <vector>

namespace loom::core {

class TaskTree {
 public:
  TaskTree() = default;
  // parent: n entries, each -1 or in (k, n); weight: n finite non-negative entries (for instance
  // flops). Throws Error naming the first node that breaks either rule.
  TaskTree(std::vector<int> parent, const std::vector<double>& weight, double min_task_weight);

  int size() const { return static_cast<int>(parent_.size()); }
  // Number of tasks the nodes were grouped into.
  int tasks() const { return static_cast<int>(task_parent_.size()); }
  const std::vector<int>& parent() const { return parent_; }

  int run_up(const std::function<bool(int)>& body) const;
  int run_down(const std::function<bool(int)>& body) const;

 private:
  std::vector<int> parent_;
  std::vector<int> task_start_, task_nodes_;  // task t: nodes task_nodes_[task_start_[t]..[t+1]), ascending
  std::vector<int> task_parent_;              // -1 for the tasks of roots
  std::vector<int> child_start_, children_;   // task t's child tasks
};

}  // namespace loom::core
