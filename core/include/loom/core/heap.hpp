#pragma once
// Process-wide allocator policy, for programs (the `loom` command, the benchmarks) to choose in
// main(); library code never calls it.
namespace loom::core {

// Keeps freed memory in the process's heap for later allocations instead of handing it back to
// the kernel (glibc: blocks are carved from the heap rather than mapped on their own, and the heap
// top is not trimmed below 1 GiB of free space; a request larger than a worker thread's arena,
// about 64 MiB, may still be mapped on its own). A run frees and allocates again, after every
// remesh, the same large buffers (the factor, the system matrix, the assembly and collision
// buffers); memory fresh from the kernel costs a page fault per page on first touch, which was
// about a tenth of a frame at 65,536 faces (docs/SCENES.md, Performance). Freed blocks are
// reused, so peak memory stays about the same (within 2% on the frame benchmark and
// sheet_on_sphere). Returns false when the C library refused either setting (one of them may
// then be in force) or is not glibc.
bool retain_freed_memory();

}  // namespace loom::core
