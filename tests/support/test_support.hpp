#pragma once
// Helpers for Loom's tests: the loom program, temporary folders, the source tree, seeds and
// seeded random draws.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "loom/core/violation.hpp"

namespace loom::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together
};

// Runs a shell command line and captures its output.
CommandResult run_command(const std::string& cmd);
// Runs the built `loom` program with the given argument string.
CommandResult run_loom(const std::string& args);
// A fresh empty folder under the build's temporary area, named after the current test.
std::string temp_dir();
// Writes text to a file inside `dir`; returns its path.
std::string write_text(const std::string& dir, const std::string& name, const std::string& text);
std::string source_dir();
// The whole content of a file ("" when it cannot be read).
std::string read_file(const std::string& path);
// The number of lines of a file (0 when it cannot be read), e.g. a run's telemetry.jsonl.
int count_lines(const std::string& path);
// A run's telemetry.jsonl, one JSON text per frame without the timings that differ between any
// two runs (wall_s, phases, collision_seconds): runs that must agree bit for bit compare equal.
std::vector<std::string> telemetry_untimed(const std::string& run_dir);
// Whether some violation has this kind and, when `where_part` is given, names it in its `where`.
bool has_violation(const std::vector<core::Violation>& vs, const std::string& kind, const std::string& where_part = "");
// A run's telemetry.jsonl, one JSON object per frame, as written.
std::vector<nlohmann::json> read_telemetry(const std::string& run_dir);
// The world positions of an OBJ file's `v` lines, in order.
std::vector<Eigen::Vector3d> obj_vertices(const std::string& path);
// Seed for randomized tests: LOOM_SEED from the environment, else `fallback`. Tests print it.
// Every random draw of a test comes from a std::mt19937_64 seeded with it (never std::rand or
// Eigen's Random(), which use the global std::rand state the printed seed does not reproduce).
std::uint64_t test_seed(std::uint64_t fallback);

// An Eigen matrix or vector with every coefficient drawn uniformly from [lo, hi) by `rng`,
// column by column (the replacement for Eigen's Random()). Fixed sizes take the defaults:
// random_matrix<Eigen::Matrix3d>(rng); dynamic ones their size: random_matrix<Eigen::VectorXd>(rng, n).
template <class M>
M random_matrix(std::mt19937_64& rng, Eigen::Index rows = M::RowsAtCompileTime,
                Eigen::Index cols = M::ColsAtCompileTime, double lo = -1.0, double hi = 1.0) {
  std::uniform_real_distribution<double> d(lo, hi);
  M out;
  out.resize(rows, cols);
  for (Eigen::Index j = 0; j < out.cols(); ++j)
    for (Eigen::Index i = 0; i < out.rows(); ++i) out(i, j) = d(rng);
  return out;
}

}  // namespace loom::test
