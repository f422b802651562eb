// TaskTree (task_tree.hpp) on oneTBB: each task starts when the tasks it depends on are done.
#include "loom/core/task_tree.hpp"

#include <atomic>
#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include <tbb/parallel_for_each.h>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"

namespace loom::core {

TaskTree::TaskTree(std::vector<int> parent, const std::vector<double>& weight, double min_task_weight)
    : parent_(std::move(parent)) {
  const int n = size();
  if (weight.size() != parent_.size())
    throw Error("task tree: " + std::to_string(weight.size()) + " weights for " + std::to_string(n) + " nodes");
  for (int k = 0; k < n; ++k) {
    const int p = parent_[k];
    if (p != -1 && (p <= k || p >= n))
      throw Error("task tree: node " + std::to_string(k) + " has parent " + std::to_string(p) +
                  " (a parent must be above its child and below " + std::to_string(n) + ", or -1)");
    if (!(std::isfinite(weight[k]) && weight[k] >= 0))
      throw Error("task tree: node " + std::to_string(k) + " has weight " + std::to_string(weight[k]));
  }
  // Subtree weights, children before parents (they are below them).
  std::vector<double> subtree(weight);
  for (int k = 0; k < n; ++k)
    if (parent_[k] >= 0) subtree[parent_[k]] += subtree[k];
  // Each heavy node is a task; a light node whose parent is heavy (or absent) heads a task that
  // holds its whole subtree. Parents are visited first, so a light node below a light one joins
  // its parent's task. Tasks are numbered by their top node's index in increasing order, so a
  // task's parent task has a larger number.
  std::vector<int> top_task(n, -1);  // task of each task's top node
  std::vector<int> task_of(n);
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const int p = parent_[k];
    const bool heavy = subtree[k] >= min_task_weight;
    if (heavy || p < 0 || subtree[p] >= min_task_weight) top_task[k] = count++;
  }
  for (int k = n - 1; k >= 0; --k) {
    const int p = parent_[k];
    task_of[k] = top_task[k] >= 0 ? top_task[k] : task_of[p];
  }
  task_start_.assign(count + 1, 0);
  for (int k = 0; k < n; ++k) ++task_start_[task_of[k] + 1];
  for (int t = 0; t < count; ++t) task_start_[t + 1] += task_start_[t];
  task_nodes_.resize(n);
  std::vector<int> fill(task_start_.begin(), task_start_.end() - 1);
  for (int k = 0; k < n; ++k) task_nodes_[fill[task_of[k]]++] = k;
  task_parent_.assign(count, -1);
  for (int k = 0; k < n; ++k) {
    const int t = top_task[k], p = parent_[k];
    if (t >= 0 && p >= 0) task_parent_[t] = task_of[p];
  }
  child_start_.assign(count + 1, 0);
  for (int t = 0; t < count; ++t)
    if (task_parent_[t] >= 0) ++child_start_[task_parent_[t] + 1];
  for (int t = 0; t < count; ++t) child_start_[t + 1] += child_start_[t];
  children_.resize(child_start_[count]);
  fill.assign(child_start_.begin(), child_start_.end() - 1);
  for (int t = 0; t < count; ++t)
    if (task_parent_[t] >= 0) children_[fill[task_parent_[t]]++] = t;
}

namespace {
// What one run shares between its tasks: which nodes failed, and the exceptions thrown.
struct RunState {
  explicit RunState(int n) : failed(n, 0), thrown(n) {}
  std::vector<char> failed;  // written by the node's task only, read by dependants after it
  std::vector<std::exception_ptr> thrown;
  int result() const {
    for (std::size_t k = 0; k < thrown.size(); ++k)
      if (thrown[k]) std::rethrow_exception(thrown[k]);
    for (std::size_t k = 0; k < failed.size(); ++k)
      if (failed[k] == 1) return static_cast<int>(k);
    return -1;
  }
};
constexpr char kFailed = 1, kSkipped = 2;

void run_node(const std::function<bool(int)>& body, int k, bool blocked, RunState& s) {
  if (blocked) {
    s.failed[k] = kSkipped;
    return;
  }
  try {
    if (!body(k)) s.failed[k] = kFailed;
  } catch (...) {
    s.thrown[k] = std::current_exception();
    s.failed[k] = kFailed;
  }
}
}  // namespace

int TaskTree::run_up(const std::function<bool(int)>& body) const {
  const int n = size(), count = tasks();
  RunState s(n);
  // A node is blocked when one of its children failed or was skipped; children are below it and
  // in this task or in a task that finished before this one started.
  std::vector<std::atomic<char>> child_bad(n);  // zero; two children may set it at once
  auto run_task = [&](int t) {
    for (int i = task_start_[t]; i < task_start_[t + 1]; ++i) {
      const int k = task_nodes_[i];
      run_node(body, k, child_bad[k].load(std::memory_order_relaxed) != 0, s);
      const int p = parent_[k];
      // set before p's task can start: the pending counter below orders it
      if (p >= 0 && s.failed[k]) child_bad[p].store(1, std::memory_order_relaxed);
    }
  };
  if (count <= 1 || max_threads() == 1) {
    for (int t = 0; t < count; ++t) run_task(t);  // a task's children have smaller numbers
    return s.result();
  }
  const std::unique_ptr<std::atomic<int>[]> pending(new std::atomic<int>[count]);
  std::vector<int> ready;
  for (int t = 0; t < count; ++t) {
    const int c = child_start_[t + 1] - child_start_[t];
    pending[t].store(c, std::memory_order_relaxed);
    if (c == 0) ready.push_back(t);
  }
  tbb::parallel_for_each(ready.begin(), ready.end(), [&](int t, tbb::feeder<int>& feeder) {
    run_task(t);
    const int p = task_parent_[t];
    if (p >= 0 && pending[p].fetch_sub(1, std::memory_order_acq_rel) == 1) feeder.add(p);
  });
  return s.result();
}

int TaskTree::run_down(const std::function<bool(int)>& body) const {
  const int n = size(), count = tasks();
  RunState s(n);
  auto run_task = [&](int t) {
    for (int i = task_start_[t + 1] - 1; i >= task_start_[t]; --i) {
      const int k = task_nodes_[i];
      const int p = parent_[k];
      run_node(body, k, p >= 0 && s.failed[p] != 0, s);
    }
  };
  if (count <= 1 || max_threads() == 1) {
    for (int t = count - 1; t >= 0; --t) run_task(t);
    return s.result();
  }
  std::vector<int> roots;
  for (int t = 0; t < count; ++t)
    if (task_parent_[t] < 0) roots.push_back(t);
  tbb::parallel_for_each(roots.begin(), roots.end(), [&](int t, tbb::feeder<int>& feeder) {
    run_task(t);
    for (int c = child_start_[t]; c < child_start_[t + 1]; ++c)
      feeder.add(children_[c]);
  });
  return s.result();
}

}  // namespace loom::core
