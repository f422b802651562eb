#include "loom/core/violation.hpp"

#include <sstream>

namespace loom::core {

std::string format_violations(const std::vector<Violation>& vs, std::size_t max_lines) {
  std::ostringstream os;
  for (std::size_t i = 0; i < vs.size() && i < max_lines; ++i) {
    if (i) os << '\n';
    os << vs[i].kind << " at " << vs[i].where;
    if (!vs[i].detail.empty()) os << ": " << vs[i].detail;
  }
  if (vs.size() > max_lines) os << "\n... and " << (vs.size() - max_lines) << " more";
  return os.str();
}

}  // namespace loom::core
