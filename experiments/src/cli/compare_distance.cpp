// The distance table of `loom compare --distance`.
#include "compare_distance.hpp"

#include <cstdlib>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "loom/core/errors.hpp"

namespace loom::experiments {

std::vector<int> parse_frame_list(const std::string& text, const std::string& flag) {
  std::vector<int> frames;
  std::string item;
  std::istringstream in(text);
  const bool trailing = !text.empty() && text.back() == ',';
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || end == item.c_str() || *end || v < 0 || v > 99999)
      throw Error("--" + flag + ": expected frame numbers 0..99999 separated by commas, got '" + item + "' in '" +
                  text + "'");
    frames.push_back(static_cast<int>(v));
  }
  if (frames.empty() || trailing) throw Error("--" + flag + ": expected frame numbers separated by commas, got '" + text + "'");
  return frames;
}

void print_distance_table(const analysis::RunDistance& d, std::ostream& out) {
  auto fmt = [](double v) {
    std::ostringstream os;
    os << std::setprecision(6) << v;
    return os.str();
  };
  out << "\ndistance between the cloth surfaces (m; A = first run, B = second)\n" << std::left;
  out << std::setw(8) << "frame" << std::setw(7) << "cloth" << std::setw(14) << "hausdorff" << std::setw(14)
      << "upper bound" << std::setw(14) << "A->B" << std::setw(14) << "B->A" << std::setw(14) << "mean" << "\n";
  for (const auto& r : d.rows)
    out << std::setw(8) << r.frame << std::setw(7) << r.cloth << std::setw(14) << fmt(r.distance.hausdorff)
        << std::setw(14) << fmt(r.distance.hausdorff_upper) << std::setw(14) << fmt(r.distance.a_to_b.value)
        << std::setw(14) << fmt(r.distance.b_to_a.value) << std::setw(14) << fmt(r.distance.mean) << "\n";
  for (const auto& m : d.per_cloth)
    out << "cloth " << m.cloth << ": hausdorff max " << fmt(m.hausdorff_max) << " (frame " << m.hausdorff_frame
        << "), mean max " << fmt(m.mean_max) << " (frame " << m.mean_frame << ") over " << d.frames.size()
        << " frame(s)\n";
  if (d.capped) out << "warning: a Hausdorff search reached its subdivision cap; the upper bounds still hold\n";
}

}  // namespace loom::experiments
