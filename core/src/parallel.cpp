// The chunk runner of the deterministic parallel loops (see parallel.hpp) on oneTBB.
#include "loom/core/parallel.hpp"

#include <algorithm>
#include <exception>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace loom::core {

void run_chunks(std::size_t chunks, const std::function<void(std::size_t)>& body) {
  if (chunks == 0) return;
  if (chunks == 1) {  // no scheduling for a loop that is one chunk
    body(0);
    return;
  }
  std::vector<std::exception_ptr> failure(chunks);
  // One task per chunk at most (grain 1, simple partitioner): the chunks are the unit of work,
  // whatever thread runs them.
  // Isolated: a thread waiting for this loop's chunks takes no unrelated task meanwhile (a loop
  // nested in a task of a task tree would otherwise wait behind a whole subtree).
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t k = r.begin(); k != r.end(); ++k) {
            try {
              body(k);
            } catch (...) {
              failure[k] = std::current_exception();
            }
          }
        },
        tbb::simple_partitioner());
  });
  for (const std::exception_ptr& e : failure)
    if (e) std::rethrow_exception(e);
}

int max_threads() {
  // global_control only lowers the limit: above the arena's concurrency (the cores) it has no effect
  const std::size_t limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  const std::size_t arena = static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
  return static_cast<int>(std::min(limit, arena));
}

}  // namespace loom::core
