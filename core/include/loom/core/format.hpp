#pragma once
// Numbers in messages: the shortest text that reads back as the same double ("1e-09", "0.25",
// "inf", "nan"), never std::to_string's fixed six decimals, which print 1e-9 as "0.000000".
#include <charconv>
#include <cmath>
#include <string>

namespace loom {

inline std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace loom
