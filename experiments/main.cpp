// The `loom` program: every subcommand lives in loom::experiments (see cli.hpp).
#include <iostream>

#include "loom/core/heap.hpp"
#include "loom/experiments/cli.hpp"

int main(int argc, char** argv) {
  loom::core::retain_freed_memory();  // fewer page faults per frame (core/heap.hpp)
  std::vector<std::string> args(argv + 1, argv + argc);
  return loom::experiments::run_cli(args, std::cout, std::cerr);
}
