#pragma once
// The triangle budget: every command that creates triangles (the sheet generator, static and
// dynamic remeshing) estimates how many before it starts and refuses above a limit, so that a
// typo (`--size 1e-9`, `nx = 100000`) ends at once with a message instead of filling the memory.
// CGAL-free.
#include <charconv>
#include <cmath>
#include <string>

#include "loom/core/format.hpp"

namespace loom::core {

// Default limit on the triangles of one mesh made by a command (`--max-faces`, scene key
// `remesh.max_faces`): a few million triangles, about 2 GB with the mesh, its attributes and
// the physics state.
inline constexpr int default_max_faces = 4'000'000;

// An estimate to three significant digits ("2e+10", "4.32e+06", "150").
inline std::string approx_count(double v) {
  if (!std::isfinite(v)) return num(v);
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 3);
  return std::string(buf, r.ptr);
}

// "about E triangles, above the limit of L (raise it with RAISE)".
inline std::string face_budget_exceeded(double estimate, long limit, const std::string& raise_with) {
  return "about " + approx_count(estimate) + " triangles, above the limit of " + std::to_string(limit) +
         " (raise it with " + raise_with + ")";
}

}  // namespace loom::core
