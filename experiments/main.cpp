// The `loom` program: every subcommand lives in loom::experiments (see cli.hpp).
#include <iostream>

#include "loom/experiments/cli.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return loom::experiments::run_cli(args, std::cout, std::cerr);
}
