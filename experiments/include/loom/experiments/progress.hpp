#pragma once
// A progress reporter for long loops (`loom run`, `loom study`): on a terminal, one bar redrawn
// in place with the count, rate and ETA; otherwise plain lines at a slow period (log files,
// pipes). It writes only to the stream it is given, and at most once per interval.
#include <functional>
#include <iosfwd>
#include <string>

namespace loom::experiments {

struct ProgressParams {
  double terminal_interval_s = 0.1;  // s: fastest redraw of the bar on a terminal
  double plain_interval_s = 10.0;    // s: fastest period of plain lines
  int bar_width = 30;                // characters between the brackets
  double rate_min_elapsed_s = 0.05;  // s: rate and ETA are shown once this much time has passed
  std::string unit = "frames";       // what is counted
};

enum class ProgressMode { Auto, Terminal, Plain };

// True when `os` is std::cout, std::cerr or std::clog and that file descriptor is a terminal.
bool is_terminal(const std::ostream& os);

// "0:07", "12:30", "1:02:03": a duration in seconds, rounded to whole seconds.
std::string format_duration(double seconds);

class ProgressReporter {
 public:
  using Clock = std::function<double()>;  // seconds, monotonic
  // `total` <= 0: unknown (no bar, no percentage, no ETA). Auto mode asks is_terminal(os).
  ProgressReporter(std::ostream& os, long total, std::string label, ProgressMode mode = ProgressMode::Auto,
                   ProgressParams params = {}, Clock clock = {});
  // Reports `done` items finished; writes only when the interval since the last write passed.
  void update(long done);
  // Writes the final state (always) and ends the bar's line. Idempotent.
  void finish();
  bool terminal() const { return terminal_; }
  // The status text for `done` items after `elapsed` seconds (no carriage return or newline).
  std::string status(long done, double elapsed) const;

 private:
  void write(long done, double now, bool final);
  std::ostream& os_;
  long total_;
  std::string label_;
  bool terminal_;
  ProgressParams params_;
  Clock clock_;
  double start_ = 0.0;
  double last_write_ = 0.0;
  bool written_ = false, finished_ = false;
  long done_ = 0;
  std::size_t last_len_ = 0;
};

}  // namespace loom::experiments
