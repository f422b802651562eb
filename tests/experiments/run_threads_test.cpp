// loom run --threads N and the scene key `threads`: a run with one thread and a run with two
// write the same frames byte for byte and the same telemetry (timings aside), with self and
// obstacle contacts; summary.json records the thread limit; a run resumes with another count.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;

namespace {
std::string scene(const std::string& name) { return loom::test::source_dir() + "/experiments/scenes/" + name; }
std::vector<std::string> frame_files(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir + "/frames")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}
json summary(const std::string& dir) { return json::parse(loom::test::read_file(dir + "/summary.json")); }
// Frames of self_fold with self-contact pairs (the sheet folds onto itself and the ground).
constexpr int kFrames = 15;
}  // namespace

TEST(RunThreads, OneAndTwoThreadsWriteIdenticalRuns) {
  const std::string dir = loom::test::temp_dir();
  const std::string args = "run " + scene("self_fold.json") + " --frames " + std::to_string(kFrames) + " --quiet";
  const auto one = loom::test::run_loom(args + " --threads 1 --out " + dir + "/one");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const auto two = loom::test::run_loom(args + " --threads 2 --out " + dir + "/two");
  ASSERT_EQ(two.exit_code, 0) << two.out;
  const auto names = frame_files(dir + "/one");
  ASSERT_EQ(names, frame_files(dir + "/two"));
  ASSERT_EQ(names.size(), static_cast<std::size_t>(2 * (kFrames + 1)));  // cloth and obstacle per frame
  for (const auto& n : names)
    EXPECT_EQ(loom::test::read_file(dir + "/one/frames/" + n), loom::test::read_file(dir + "/two/frames/" + n)) << n;
  const auto t1 = loom::test::telemetry_untimed(dir + "/one"), t2 = loom::test::telemetry_untimed(dir + "/two");
  EXPECT_EQ(t1, t2);
  // The runs had contacts to decide: self and obstacle proximity pairs.
  int self_pairs = 0, obstacle_pairs = 0;
  for (const std::string& line : t1) {
    const json t = json::parse(line);
    self_pairs += t.value("proximity_pairs_self", 0), obstacle_pairs += t.value("proximity_pairs_obstacle", 0);
  }
  EXPECT_GT(self_pairs, 100);
  EXPECT_GT(obstacle_pairs, 100);
  // The thread limit in force: 1, and 2 unless the machine has a single core.
  EXPECT_EQ(summary(dir + "/one")["threads"], 1);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(summary(dir + "/two")["threads"], std::min(2, cores));
}

TEST(RunThreads, SceneKeySetsTheCountAndTheOptionOverridesIt) {
  const std::string dir = loom::test::temp_dir();
  const std::string s = loom::test::write_text(dir, "s.json", R"({
    "cloths": [{"sheet": {"nx": 4, "ny": 4}, "remesh": {"enabled": false}}],
    "handles": [{"vertices": [0]}], "end_frame": 2, "threads": 1})");
  auto r = loom::test::run_loom("run " + s + " --out " + dir + "/a --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(summary(dir + "/a")["threads"], 1);
  EXPECT_EQ(json::parse(loom::test::read_file(dir + "/a/config.json"))["threads"], 1);
  // Resuming with another count is allowed (it changes no result) and continues the run.
  r = loom::test::run_loom("run " + s + " --out " + dir + "/a --quiet --resume --frames 4 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(summary(dir + "/a")["frames"], 4);  // frames 1..4 simulated
  // Without the key: "all" in the resolved configuration, every core in force.
  const std::string d = loom::test::write_text(dir, "d.json", R"({
    "cloths": [{"sheet": {"nx": 4, "ny": 4}, "remesh": {"enabled": false}}],
    "handles": [{"vertices": [0]}], "end_frame": 1})");
  r = loom::test::run_loom("run " + d + " --out " + dir + "/b --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(json::parse(loom::test::read_file(dir + "/b/config.json"))["threads"], "all");
  EXPECT_EQ(summary(dir + "/b")["threads"], static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}
