#include "loom/experiments/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace loom::experiments {

bool is_terminal(const std::ostream& os) {
  if (&os == &std::cout) return ::isatty(STDOUT_FILENO) == 1;
  if (&os == &std::cerr || &os == &std::clog) return ::isatty(STDERR_FILENO) == 1;
  return false;
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

ProgressReporter::ProgressReporter(std::ostream& os, long total, std::string label, ProgressMode mode,
                                   ProgressParams params, Clock clock)
    : os_(os), total_(total), label_(std::move(label)), params_(std::move(params)), clock_(std::move(clock)) {
  if (!clock_) {
    clock_ = [] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
  }
  terminal_ = mode == ProgressMode::Terminal || (mode == ProgressMode::Auto && is_terminal(os_));
  start_ = clock_();
  last_write_ = start_;
}

std::string ProgressReporter::status(long done, double elapsed) const {
  const double rate = elapsed >= params_.rate_min_elapsed_s && elapsed > 0 && done > 0 ? done / elapsed : 0.0;
  char rate_buf[32];
  if (rate > 0)
    std::snprintf(rate_buf, sizeof rate_buf, rate >= 10 ? "%.0f" : "%.2g", rate);
  else
    std::snprintf(rate_buf, sizeof rate_buf, "--");
  const std::string rate_s = std::string(rate_buf) + " " + params_.unit + "/s";
  std::string eta = "--";
  if (total_ > 0 && rate > 0) eta = format_duration(std::max(0L, total_ - done) / rate);
  std::string s = label_.empty() ? std::string() : label_ + (terminal_ ? " " : ": ");
  const std::string count = std::to_string(done) + (total_ > 0 ? "/" + std::to_string(total_) : "") + " " + params_.unit;
  if (terminal_) {
    if (total_ > 0) {
      const double f = std::clamp(static_cast<double>(done) / total_, 0.0, 1.0);
      const int filled = static_cast<int>(std::floor(f * params_.bar_width));
      s += "[" + std::string(filled, '#') + std::string(params_.bar_width - filled, '-') + "] ";
    }
    s += count + "  " + rate_s + (total_ > 0 ? "  ETA " + eta : "");
  } else {
    s += count;
    if (total_ > 0) s += " (" + std::to_string(static_cast<int>(std::floor(100.0 * done / total_))) + "%)";
    s += ", " + rate_s + (total_ > 0 ? ", ETA " + eta : "") + ", elapsed " + format_duration(elapsed);
  }
  return s;
}

void ProgressReporter::write(long done, double now, bool final) {
  std::string s = status(done, now - start_);
  if (terminal_) {
    // Redraw in place; pad with spaces so a shorter line hides the previous one.
    const std::size_t len = s.size();
    if (len < last_len_) s += std::string(last_len_ - len, ' ');
    last_len_ = len;
    os_ << '\r' << s;
    if (final) os_ << '\n';
  } else {
    os_ << s << '\n';
  }
  os_.flush();
  last_write_ = now;
  written_ = true;
}

void ProgressReporter::update(long done) {
  if (finished_) return;
  done_ = done;
  const double now = clock_();
  const double interval = terminal_ ? params_.terminal_interval_s : params_.plain_interval_s;
  if (now - last_write_ >= interval || (terminal_ && !written_)) write(done, now, false);
}

void ProgressReporter::finish() {
  if (finished_) return;
  finished_ = true;
  write(done_, clock_(), true);
}

}  // namespace loom::experiments
