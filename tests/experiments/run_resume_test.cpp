// loom run's output folder policy (a folder holding a run is refused unless --overwrite or
// --resume), checkpoints and --resume (bit-identical continuation), and SIGTERM/SIGINT (the run
// stops at the end of a frame with "completed": false and resumes from there).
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
std::string scene(const std::string& name) { return loom::test::source_dir() + "/experiments/scenes/" + name; }
std::string frame(const std::string& dir, int f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/frames/%05d.obj", f);
  return dir + buf;
}
int telemetry_lines(const std::string& dir) { return loom::test::count_lines(dir + "/telemetry.jsonl"); }
}  // namespace

TEST(RunDir, RefusesAFolderHoldingARun) {
  const std::string dir = loom::test::temp_dir() + "/out";
  ASSERT_EQ(loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 2 --quiet").exit_code, 0);
  const auto again = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 1 --quiet");
  EXPECT_EQ(again.exit_code, 2) << again.out;
  EXPECT_NE(again.out.find("already holds a run with 3 cloth frame files"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("--overwrite"), std::string::npos) << again.out;
  EXPECT_TRUE(fs::exists(frame(dir, 2))) << "a refused run must not touch the folder";
}

TEST(RunDir, OverwriteClearsTheRunButNoOtherFile) {
  const std::string dir = loom::test::temp_dir() + "/out";
  ASSERT_EQ(loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 3 --quiet").exit_code, 0);
  loom::test::write_text(dir, "notes.txt", "mine\n");
  const auto r = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 1 --quiet --overwrite");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(frame(dir, 1)));
  EXPECT_FALSE(fs::exists(frame(dir, 2))) << "frames of the earlier run stayed";
  EXPECT_EQ(telemetry_lines(dir), 2);
  EXPECT_EQ(loom::test::read_file(dir + "/notes.txt"), "mine\n");
  // A folder with files that are not a run is used as it is, and its files stay.
  const std::string other = loom::test::temp_dir() + "/other";
  fs::create_directories(other);
  loom::test::write_text(other, "scene_notes.txt", "x");
  ASSERT_EQ(loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + other + " --frames 1 --quiet").exit_code, 0);
  EXPECT_TRUE(fs::exists(other + "/scene_notes.txt"));
}

TEST(RunDir, OptionErrors) {
  const std::string dir = loom::test::temp_dir() + "/out";
  auto r = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --overwrite --resume");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--overwrite and --resume exclude each other"), std::string::npos) << r.out;
  r = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --checkpoint-every -1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--checkpoint-every"), std::string::npos) << r.out;
  const std::string file = loom::test::write_text(fs::path(dir).parent_path().string(), "file", "");
  r = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + file + " --frames 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("exists and is not a folder"), std::string::npos) << r.out;
}

// An adaptive scene with remeshing, collisions and handles: a run stopped at frame 2 and resumed
// to frame 5 ends with the same files as one that ran to frame 5 at once.
TEST(RunResume, ContinuesBitForBit) {
  const std::string base = loom::test::temp_dir();
  const std::string whole = base + "/whole", parts = base + "/parts";
  const std::string s = scene("sheet_on_box.json");
  ASSERT_EQ(loom::test::run_loom("run " + s + " --out " + whole + " --frames 5 --quiet").exit_code, 0);
  ASSERT_EQ(loom::test::run_loom("run " + s + " --out " + parts + " --frames 2 --quiet").exit_code, 0);
  const auto r = loom::test::run_loom("run " + s + " --out " + parts + " --frames 5 --quiet --resume");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("resuming " + parts + " from frame 2"), std::string::npos) << r.out;
  for (int f = 0; f <= 5; ++f) EXPECT_EQ(loom::test::read_file(frame(whole, f)), loom::test::read_file(frame(parts, f))) << "frame " << f;
  EXPECT_EQ(loom::test::telemetry_untimed(whole), loom::test::telemetry_untimed(parts));
  const json summary = json::parse(loom::test::read_file(parts + "/summary.json"));
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["completed"], true);
  EXPECT_EQ(summary["frames"], 5);
  // Resuming a finished run to the same end changes nothing; asking for fewer frames is refused.
  const auto done = loom::test::run_loom("run " + s + " --out " + parts + " --frames 5 --quiet --resume");
  EXPECT_EQ(done.exit_code, 0) << done.out;
  const auto fewer = loom::test::run_loom("run " + s + " --out " + parts + " --frames 3 --quiet --resume");
  EXPECT_EQ(fewer.exit_code, 2);
  EXPECT_NE(fewer.out.find("beyond the last frame asked for"), std::string::npos) << fewer.out;
}

TEST(RunResume, RefusesAnotherSceneAndADamagedCheckpoint) {
  const std::string dir = loom::test::temp_dir() + "/out";
  ASSERT_EQ(loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 2 --quiet").exit_code, 0);
  auto r = loom::test::run_loom("run " + scene("free_fall.json") + " --out " + dir + " --frames 4 --quiet --resume");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("another scene or other options"), std::string::npos) << r.out;
  r = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 4 --quiet --resume --uniform");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("another scene or other options"), std::string::npos) << r.out;
  const std::string ck = dir + "/checkpoint.bin";
  const std::string bytes = loom::test::read_file(ck);
  ASSERT_GT(bytes.size(), 100u);
  std::ofstream(ck, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  r = loom::test::run_loom("run " + scene("hanging_sheet.json") + " --out " + dir + " --frames 4 --quiet --resume");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("checkpoint.bin"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(frame(dir, 2))) << "a failed resume must leave the folder as it was";
  EXPECT_EQ(telemetry_lines(dir), 3);
}

// SIGTERM (and SIGINT) let the frame finish, write summary.json with "completed": false and one
// line that says how to continue; --resume then ends with the uninterrupted run's last frame.
TEST(RunResume, SignalStopsCleanlyAndResumes) {
  const std::string base = loom::test::temp_dir();
  const std::string whole = base + "/whole", parts = base + "/parts";
  const std::string s = scene("hanging_sheet.json");
  ASSERT_EQ(loom::test::run_loom("run " + s + " --out " + whole + " --frames 40 --quiet").exit_code, 0);
  for (int sig : {SIGTERM, SIGINT}) {
    fs::remove_all(parts);
    const pid_t pid = loom::test::spawn_process({LOOM_LOOM_EXE, "run", s, "--out", parts, "--frames", "40", "--quiet"}, base + "/log");
    ASSERT_GT(pid, 0);
    const auto t0 = std::chrono::steady_clock::now();
    while (telemetry_lines(parts) < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    kill(pid, sig);
    const auto r = loom::test::wait_process(pid, 60, base + "/log");
    EXPECT_EQ(r.exit_code, 128 + sig) << r.output;
    EXPECT_NE(r.output.find(sig == SIGINT ? "stopped by SIGINT after frame" : "stopped by SIGTERM after frame"),
              std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--resume"), std::string::npos) << r.output;
    const json summary = json::parse(loom::test::read_file(parts + "/summary.json"));
    EXPECT_EQ(summary["completed"], false);
    EXPECT_EQ(summary["status"], "interrupted");
    if (summary["frames"].get<int>() < 40) {
      const auto cmp = loom::test::run_loom("compare " + whole + " " + parts);
      EXPECT_NE(cmp.out.find("warning: " + parts + " is incomplete"), std::string::npos) << cmp.out;
    }
    const auto resumed = loom::test::run_loom("run " + s + " --out " + parts + " --frames 40 --quiet --resume");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
    EXPECT_EQ(loom::test::read_file(frame(whole, 40)), loom::test::read_file(frame(parts, 40)));
    EXPECT_EQ(loom::test::telemetry_untimed(whole), loom::test::telemetry_untimed(parts));
  }
}

// --resume without a checkpoint (a run with --checkpoint-every 0, or killed before its first)
// says so and starts again at frame 0, replacing the earlier outputs.
TEST(RunResume, WithoutACheckpointStartsAtFrameZero) {
  const std::string dir = loom::test::temp_dir() + "/out";
  const std::string s = scene("hanging_sheet.json");
  ASSERT_EQ(loom::test::run_loom("run " + s + " --out " + dir + " --frames 3 --quiet --checkpoint-every 0").exit_code, 0);
  EXPECT_FALSE(fs::exists(dir + "/checkpoint.bin"));
  const auto r = loom::test::run_loom("run " + s + " --out " + dir + " --frames 2 --quiet --resume");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("no checkpoint in " + dir + "; starting at frame 0"), std::string::npos) << r.out;
  EXPECT_EQ(telemetry_lines(dir), 3);
  EXPECT_FALSE(fs::exists(frame(dir, 3))) << "the earlier run's frames stayed";
}
