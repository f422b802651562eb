#pragma once
// Little binary streams for checkpoints: raw values out, and a reader that names its source and
// what it was reading when the data ends early. Native byte order: checkpoints are for resuming
// on the machine that wrote them, not an exchange format. CGAL-free header.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::core {

template <class T>
void put_raw(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

class BinaryReader {
 public:
  // `what_prefix` starts every message ("checkpoint", "mesh image").
  BinaryReader(std::istream& in, std::string source, std::string what_prefix)
      : in_(in), source_(std::move(source)), prefix_(std::move(what_prefix)) {}
  template <class T>
  T get(const char* what) {
    T v{};
    if (!in_.read(reinterpret_cast<char*>(&v), sizeof v)) fail(std::string("truncated while reading ") + what);
    return v;
  }
  // A count that must not exceed `bound` (a damaged length must not allocate the machine).
  std::uint64_t count(const char* what, std::uint64_t bound) {
    const auto n = get<std::uint64_t>(what);
    if (n > bound) fail(std::string(what) + " " + std::to_string(n) + " exceeds " + std::to_string(bound));
    return n;
  }
  [[noreturn]] void fail(const std::string& what) const { throw ParseError(source_, 0, prefix_ + " " + what); }
  std::istream& stream() { return in_; }

 private:
  std::istream& in_;
  std::string source_, prefix_;
};

}  // namespace loom::core
