// Per-vertex element corners in element order (see vertex_corners.hpp).
#include "loom/physics/vertex_corners.hpp"

#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

VertexCorners::VertexCorners(const int* elements, int count, int corners_per_element, int n)
    : k_(corners_per_element) {
  if (k_ < 1 || count < 0 || n < 0) throw SolverError("vertex corners: invalid sizes");
  start_.assign(static_cast<std::size_t>(n) + 1, 0);
  const std::size_t total = static_cast<std::size_t>(count) * static_cast<std::size_t>(k_);
  for (std::size_t i = 0; i < total; ++i) {
    const int v = elements[i];
    if (v < 0 || v >= n)
      throw SolverError("vertex corners: element " + std::to_string(i / static_cast<std::size_t>(k_)) +
                        " names vertex " + std::to_string(v) + " of " + std::to_string(n));
    ++start_[static_cast<std::size_t>(v) + 1];
  }
  for (int v = 0; v < n; ++v) start_[static_cast<std::size_t>(v) + 1] += start_[static_cast<std::size_t>(v)];
  entry_.resize(total);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  // a counting sort in element-major order keeps each vertex's corners in element order
  for (std::size_t i = 0; i < total; ++i)
    entry_[static_cast<std::size_t>(fill[static_cast<std::size_t>(elements[i])]++)] = static_cast<int>(i);
}

}  // namespace loom::physics
