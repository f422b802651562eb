// core::retain_freed_memory: after it, a large block that is freed and allocated again reuses
// the pages already touched, instead of fresh pages that each cost a page fault. (The policy then
// stays in force for the rest of this test program, as it does in the `loom` program.)
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cstdlib>  // before the __GLIBC__ test

#include "loom/core/heap.hpp"

namespace {
long minor_faults() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_minflt;
}
// Where the block lives: a volatile global, so that the compiler cannot drop the allocation.
char* volatile g_block = nullptr;
// Allocates, touches (one byte per 4 KiB page) and frees `bytes`; returns the minor page faults
// that took.
long faults_of_touching(std::size_t bytes) {
  const long before = minor_faults();
  g_block = static_cast<char*>(std::malloc(bytes));
  if (!g_block) return -1;
  for (std::size_t i = 0; i < bytes; i += 4096) g_block[i] = 1;
  std::free(g_block);
  return minor_faults() - before;
}
}  // namespace

TEST(Heap, AFreedLargeBlockIsReusedWithoutNewPageFaults) {
#if defined(__GLIBC__)
  ASSERT_TRUE(loom::core::retain_freed_memory());
  const std::size_t bytes = std::size_t{64} << 20;  // 16,384 pages, above any mapping threshold
  const long first = faults_of_touching(bytes);
  ASSERT_GT(first, 16) << "the first touch of fresh memory faults (else this test shows nothing)";
  const long second = faults_of_touching(bytes);
  EXPECT_LT(second, first / 10) << "first " << first << ", second " << second;
#else
  EXPECT_FALSE(loom::core::retain_freed_memory());
#endif
}
