#pragma once
// `loom compare RUN_A RUN_B --distance [--frames K,...]`: the distance part of the comparison.
#include <iosfwd>
#include <string>
#include <vector>

#include "loom/experiments/analysis/run_distance.hpp"

namespace loom::experiments {

// "25,50,100" -> {25, 50, 100}. Throws loom::Error naming the flag for an empty list, an empty
// item, a non-integer or a negative frame.
std::vector<int> parse_frame_list(const std::string& text, const std::string& flag);

// One line per frame and cloth (Hausdorff, its certified upper bound, mean, and the directed
// values), then the maxima per cloth over the frames.
void print_distance_table(const analysis::RunDistance& d, std::ostream& out);

}  // namespace loom::experiments
