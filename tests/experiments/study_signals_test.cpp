// `loom study` and its runs: the runs die with the study process, however it dies (they get
// SIGTERM and stop at the end of a frame with "completed": false), and the same command again
// resumes them from their checkpoints to the end.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "loom/core/params_io.hpp"
#include "process_support.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;

namespace {
int lines(const fs::path& p) { return loom::test::count_lines(p.string()); }
std::vector<fs::path> run_dirs(const std::string& study_out) {
  std::vector<fs::path> out;
  if (fs::is_directory(study_out + "/runs"))
    for (const auto& e : fs::directory_iterator(study_out + "/runs")) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

TEST(StudySignals, RunsStopWithTheStudyAndResume) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::source_dir() + "/experiments/scenes/hanging_sheet.json";
  const std::string study = loom::test::write_text(
      dir, "study.json", "{\"scenes\": [\"" + scene + "\"], \"frames\": 30, \"baseline\": true, \"repeat\": 2}");
  const std::string out = dir + "/out";
  for (int sig : {SIGKILL, SIGTERM}) {
    SCOPED_TRACE(sig == SIGKILL ? "study killed" : "study terminated");
    fs::remove_all(out);
    const pid_t pid = loom::test::spawn_process({LOOM_LOOM_EXE, "study", study, "--out", out, "--jobs", "2"}, dir + "/study.log");
    ASSERT_GT(pid, 0);
    // Wait until both runs are under way, then stop the study.
    const auto t0 = std::chrono::steady_clock::now();
    auto started = [&] {
      const auto runs = run_dirs(out);
      return runs.size() == 2 && lines(runs[0] / "telemetry.jsonl") >= 3 && lines(runs[1] / "telemetry.jsonl") >= 3;
    };
    while (!started() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(started());
    kill(pid, sig);
    const auto r = loom::test::wait_process(pid, 60, dir + "/study.log");
    if (sig == SIGTERM) {
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find("stopped by SIGTERM"), std::string::npos) << r.output;
    }
    // The runs stop too: each writes its summary with "completed": false within a frame or so.
    for (const fs::path& run : run_dirs(out)) {
      const auto t1 = std::chrono::steady_clock::now();
      while (!fs::exists(run / "summary.json") && std::chrono::steady_clock::now() - t1 < std::chrono::seconds(20))
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      ASSERT_TRUE(fs::exists(run / "summary.json")) << run << " kept running after the study died";
      const json s = json::parse(loom::test::read_file((run / "summary.json").string()));
      if (s["frames"].get<int>() < 30) EXPECT_EQ(s["completed"], false) << run;
      const int n = lines(run / "telemetry.jsonl");
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      EXPECT_EQ(lines(run / "telemetry.jsonl"), n) << run << " is still writing";
    }
    // The same command again resumes both runs and completes them.
    const auto again = loom::test::run_process({LOOM_LOOM_EXE, "study", study, "--out", out, "--jobs", "2"}, dir + "/again.log", 300);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    for (const fs::path& run : run_dirs(out)) {
      const json s = json::parse(loom::test::read_file((run / "summary.json").string()));
      EXPECT_EQ(s["completed"], true) << run;
      EXPECT_EQ(s["frames"], 30) << run;
      EXPECT_NE(loom::test::read_file((run / "log.txt").string()).find("resuming"), std::string::npos)
          << run << " started again instead of resuming";
    }
  }
}
