// Twenty SIGKILLs at random frames of sheet_on_box, each followed by `loom run --resume`: the
// final frame is byte-identical to an uninterrupted run's (checkpoints are exact and atomic, and
// a resumed run drops whatever a kill left half written).
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "process_support.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
int telemetry_lines(const std::string& dir) { return loom::test::count_lines(dir + "/telemetry.jsonl"); }
}  // namespace

TEST(RunResumeSlow, TwentyKillsEndBitForBit) {
  const std::uint64_t seed = loom::test::test_seed(20261216);
  std::printf("seed %llu (LOOM_SEED reproduces)\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  // 60 frames by default; LOOM_RESUME_FRAMES=200 runs the whole scene.
  const char* env = std::getenv("LOOM_RESUME_FRAMES");
  const int kFrames = env ? std::max(30, std::atoi(env)) : 60;
  constexpr int kKills = 20;
  const std::string base = loom::test::temp_dir();
  const std::string s = loom::test::source_dir() + "/experiments/scenes/sheet_on_box.json";
  const std::string whole = base + "/whole", parts = base + "/parts";
  const std::string frames = std::to_string(kFrames);
  const auto ref = loom::test::run_process({LOOM_LOOM_EXE, "run", s, "--out", whole, "--frames", frames, "--quiet"},
                                           base + "/whole.log", 600);
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  // Kill targets: 20 distinct frames in 1..kFrames-1, in increasing order.
  std::vector<int> targets;
  while (static_cast<int>(targets.size()) < kKills) {
    const int f = 1 + static_cast<int>(rng() % (kFrames - 1));
    if (std::find(targets.begin(), targets.end(), f) == targets.end()) targets.push_back(f);
  }
  std::sort(targets.begin(), targets.end());
  int kills = 0;
  for (int target : targets) {
    const pid_t pid = loom::test::spawn_process(
        {LOOM_LOOM_EXE, "run", s, "--out", parts, "--frames", frames, "--quiet", "--resume"}, base + "/part.log");
    ASSERT_GT(pid, 0);
    // Kill as soon as the target frame's telemetry appears, or a random moment after it.
    const auto t0 = std::chrono::steady_clock::now();
    while (telemetry_lines(parts) < target + 1 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 40));
    kill(pid, SIGKILL);
    const auto r = loom::test::wait_process(pid, 60, base + "/part.log");
    if (r.signal == SIGKILL) ++kills;
    else ASSERT_EQ(r.exit_code, 0) << "run ended otherwise than by the kill:\n" << r.output;
  }
  std::printf("%d of %d kills landed while the run was going (%d frames)\n", kills, kKills, kFrames);
  EXPECT_GE(kills, kKills - 2) << "most targets must be hit while the run is going";
  const auto last = loom::test::run_process({LOOM_LOOM_EXE, "run", s, "--out", parts, "--frames", frames, "--quiet", "--resume"},
                                            base + "/last.log", 600);
  ASSERT_EQ(last.exit_code, 0) << last.output;
  char name[32];
  std::snprintf(name, sizeof name, "/frames/%05d.obj", kFrames);
  const std::string a = loom::test::read_file(whole + name), b = loom::test::read_file(parts + name);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "the final frame after " << kills << " kills differs from the uninterrupted run's";
  EXPECT_EQ(telemetry_lines(whole), telemetry_lines(parts));
}
