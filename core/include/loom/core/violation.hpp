#pragma once
// One broken invariant or one defect of an input mesh, with the element it concerns.
#include <string>
#include <vector>

namespace loom::core {

struct Violation {
  std::string kind;   // stable machine-readable name, e.g. "non_manifold_edge"
  std::string where;  // element ids and/or file line, e.g. "edge 3-7 (faces 2, 5, 9)"
  std::string detail; // human explanation
};

// "kind at where: detail" lines joined by newlines (at most `max_lines`, then a count).
std::string format_violations(const std::vector<Violation>& vs, std::size_t max_lines = 20);

}  // namespace loom::core
