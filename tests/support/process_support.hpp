#pragma once
// Child processes for tests that drive the `loom` program directly: no shell, a time limit, an
// address-space limit, and the child's own peak memory and wall time (wait4). Header-only.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace loom::test {

struct ProcessResult {
  int exit_code = -1;      // when it exited
  int signal = 0;          // when a signal ended it
  bool timed_out = false;  // killed by the time limit
  double wall_s = 0;
  long max_rss_kib = 0;    // the child's peak resident memory
  std::string output;      // stdout and stderr together
};

// Starts argv[0] with the arguments, stdout and stderr to `log`, stdin from /dev/null; with
// `as_limit_bytes` > 0 the child's address space is limited to it. Returns the pid (-1 on failure).
inline pid_t spawn_process(const std::vector<std::string>& argv, const std::string& log, std::size_t as_limit_bytes = 0) {
  std::vector<std::string> copy = argv;
  std::vector<char*> cargv;
  for (auto& a : copy) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int in = open("/dev/null", O_RDONLY);
  if (out < 0 || in < 0) _exit(126);
  dup2(out, 1), dup2(out, 2), dup2(in, 0);
  if (as_limit_bytes > 0) {
    rlimit lim{as_limit_bytes, as_limit_bytes};
    setrlimit(RLIMIT_AS, &lim);
  }
  execv(cargv[0], cargv.data());
  _exit(127);
}

// Waits for the child, killing it with SIGKILL after `timeout_s` seconds (<= 0: no limit).
inline ProcessResult wait_process(pid_t pid, double timeout_s, const std::string& log) {
  ProcessResult r;
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  rusage usage{};
  for (;;) {
    const pid_t got = wait4(pid, &status, WNOHANG, &usage);
    if (got == pid) break;
    if (got < 0) return r;
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (timeout_s > 0 && waited > timeout_s && !r.timed_out) {
      r.timed_out = true;
      kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.max_rss_kib = usage.ru_maxrss;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  FILE* f = std::fopen(log.c_str(), "rb");
  if (f) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) r.output.append(buf, n);
    std::fclose(f);
  }
  return r;
}

inline ProcessResult run_process(const std::vector<std::string>& argv, const std::string& log, double timeout_s,
                                 std::size_t as_limit_bytes = 0) {
  const pid_t pid = spawn_process(argv, log, as_limit_bytes);
  if (pid < 0) return {};
  return wait_process(pid, timeout_s, log);
}

}  // namespace loom::test
