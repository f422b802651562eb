// Allocator policy (see heap.hpp).
#include "loom/core/heap.hpp"

#include <cstdlib>  // defines __GLIBC__ with the C library

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace loom::core {

namespace {
// Free space at the heap's top that is kept rather than trimmed (glibc's M_TRIM_THRESHOLD).
constexpr int kKeptHeapTop = 1 << 30;
}  // namespace

bool retain_freed_memory() {
#if defined(__GLIBC__)
  // M_MMAP_MAX 0: blocks of the main heap get no mapping of their own, so freeing one never
  // unmaps it
  return mallopt(M_MMAP_MAX, 0) == 1 && mallopt(M_TRIM_THRESHOLD, kKeptHeapTop) == 1;
#else
  return false;
#endif
}

}  // namespace loom::core
