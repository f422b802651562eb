#pragma once
// SIGINT and SIGTERM as a request to stop cleanly, for the commands that run long (`loom run`,
// `loom study`): while a StopSignals lives, either signal only records itself, and the command
// polls `requested()` at a safe point. With `second_kills`, the handler resets itself after the
// first signal, so a second one ends the process at once. The previous handlers come back when
// it is destroyed. One at a time per process.
#include <csignal>
#include <string>

namespace loom::experiments {

class StopSignals {
 public:
  explicit StopSignals(bool second_kills);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  // The signal received (SIGINT or SIGTERM), 0 when none.
  static int requested();
  // "SIGINT" or "SIGTERM".
  static std::string name(int sig);

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace loom::experiments
