// A study through a real single-node Slurm (tests/slurm/start_local_slurm.sh): submitted as one
// job array, waited for, collected; summary.csv has the local backend's rows (timings aside),
// a second submission after completion submits nothing, and one after a run was lost submits
// only it (--wait). Skips, saying why, where Slurm cannot start here; the daemons it started are
// always stopped.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::test::run_command;

namespace {

constexpr double kArrayTimeoutS = 300;  // the array must finish within this

// Stops the local cluster in `dir` when the test ends, however it ends.
struct LocalSlurm {
  std::string dir;
  ~LocalSlurm() {
    run_command(loom::test::source_dir() + "/tests/slurm/stop_local_slurm.sh " + dir);
    unsetenv("SLURM_CONF");
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// summary.csv as rows of cells, without the columns that hold timings.
std::vector<std::vector<std::string>> rows_without_timings(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(loom::test::read_file(path));
  std::vector<bool> keep;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (keep.empty())
      for (const auto& h : cells)
        keep.push_back(h.find("s_per_frame") == std::string::npos && h != "remesh_share" && h != "improve_share" &&
                       h.find("speed") == std::string::npos && h.find("time") == std::string::npos &&
                       h.find("wall") == std::string::npos);
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) kept.push_back(cells[i]);
    rows.push_back(kept);
  }
  return rows;
}

}  // namespace

TEST(StudySlurm, AblationThroughLocalSlurmMatchesLocalBackend) {
  const std::string tmp = loom::test::temp_dir();
  LocalSlurm cluster{tmp + "/cluster"};
  const auto start = run_command(loom::test::source_dir() + "/tests/slurm/start_local_slurm.sh " + cluster.dir);
  if (start.exit_code != 0)
    GTEST_SKIP() << "local Slurm could not start (tests/slurm/start_local_slurm.sh, exit " << start.exit_code
                 << "):\n" << start.out;
  setenv("SLURM_CONF", (cluster.dir + "/slurm.conf").c_str(), 1);

  // The sizing ablation's sheet on the sphere, few frames, three variants.
  const std::string study = loom::test::write_text(
      tmp, "ablation.json",
      R"({"scenes": [")" + loom::test::source_dir() + R"(/experiments/scenes/sheet_on_sphere.json"], "frames": 6,
          "baseline": true, "compare_combine": true,
          "sweeps": [{"key": "cloths[0].remesh.sizing.refine_angle", "values": [0.5]}],
          "slurm": {"time": "00:10:00", "mem": "500M", "cpus_per_task": 1}})");
  const std::string loom = LOOM_LOOM_EXE;

  auto t0 = std::chrono::steady_clock::now();
  const auto local = run_command(loom + " study " + study + " --out " + tmp + "/local --jobs 2");
  const double local_s = seconds_since(t0);
  ASSERT_EQ(local.exit_code, 0) << local.out;

  t0 = std::chrono::steady_clock::now();
  const auto submit = run_command(loom + " study " + study + " --out " + tmp + "/slurm --backend slurm");
  ASSERT_EQ(submit.exit_code, 0) << submit.out;
  ASSERT_NE(submit.out.find("submitted 3 runs as job array"), std::string::npos) << submit.out;
  const auto manifest = loom::core::read_json_file(tmp + "/slurm/slurm/manifest.json");
  ASSERT_EQ(manifest["submissions"].size(), 1u);
  ASSERT_EQ(manifest["submissions"][0]["tasks"].size(), 3u);

  std::string queue;
  for (;;) {
    const auto q = run_command("squeue --noheader --format='%i %T %R'");
    ASSERT_EQ(q.exit_code, 0) << q.out;
    queue = q.out;
    if (queue.find_first_not_of(" \n") == std::string::npos) break;
    ASSERT_LT(seconds_since(t0), kArrayTimeoutS)
        << "the job array did not finish within " << kArrayTimeoutS << " s; squeue:\n" << queue
        << run_command("tail -20 " + cluster.dir + "/log/slurmd.log " + cluster.dir + "/log/slurmctld.log").out;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const auto collect = run_command(loom + " study " + study + " --out " + tmp + "/slurm --collect");
  const double slurm_s = seconds_since(t0);
  ASSERT_EQ(collect.exit_code, 0) << collect.out << run_command("cat " + tmp + "/slurm/slurm/logs/*").out;
  std::cout << "[ study ] local backend (--jobs 2): " << local_s << " s; Slurm (submit, array, collect): " << slurm_s
            << " s\n";
  RecordProperty("local_s", std::to_string(local_s));
  RecordProperty("slurm_s", std::to_string(slurm_s));

  const auto a = rows_without_timings(tmp + "/local/summary.csv"), b = rows_without_timings(tmp + "/slurm/summary.csv");
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a, b) << "local:\n" << loom::test::read_file(tmp + "/local/summary.csv") << "slurm:\n"
                  << loom::test::read_file(tmp + "/slurm/summary.csv");
  EXPECT_TRUE(fs::exists(tmp + "/slurm/summary.md"));
  EXPECT_TRUE(fs::exists(tmp + "/slurm/plots/time_vs_vertices.png"));

  // Everything completed: the same command again submits nothing and writes the summary.
  const auto again = run_command(loom + " study " + study + " --out " + tmp + "/slurm --backend slurm");
  EXPECT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("nothing to submit"), std::string::npos) << again.out;
  EXPECT_EQ(loom::core::read_json_file(tmp + "/slurm/slurm/manifest.json")["submissions"].size(), 1u);
  EXPECT_EQ(rows_without_timings(tmp + "/slurm/summary.csv"), b);

  // A run lost: the next submission sends only it, and --wait waits for it and collects.
  fs::remove_all(tmp + "/slurm/runs/sheet_on_sphere__combine_sum");
  const auto lost = run_command("timeout " + std::to_string(static_cast<int>(kArrayTimeoutS)) + " " + loom + " study " +
                                study + " --out " + tmp + "/slurm --backend slurm --wait");
  EXPECT_EQ(lost.exit_code, 0) << lost.out;
  EXPECT_NE(lost.out.find("submitted 1 runs as job array"), std::string::npos) << lost.out;
  const auto m = loom::core::read_json_file(tmp + "/slurm/slurm/manifest.json");
  ASSERT_EQ(m["submissions"].size(), 2u);
  ASSERT_EQ(m["submissions"][1]["tasks"].size(), 1u);
  EXPECT_EQ(m["submissions"][1]["tasks"][0]["run"], "sheet_on_sphere__combine_sum");
  EXPECT_EQ(rows_without_timings(tmp + "/slurm/summary.csv"), b);
}
