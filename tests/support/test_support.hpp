#pragma once
// Helpers for Loom's tests: the loom program, temporary folders, the source tree, seeds.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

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
// The world positions of an OBJ file's `v` lines, in order.
std::vector<Eigen::Vector3d> obj_vertices(const std::string& path);
// Seed for randomized tests: LOOM_SEED from the environment, else `fallback`. Tests print it.
std::uint64_t test_seed(std::uint64_t fallback);

}  // namespace loom::test
