// loom run: the output folder (config.json, frames, telemetry.jsonl), the loop's timing and
// handles, and clear failures that keep the last good frame.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;

namespace {
std::string scene_path(const std::string& name) { return loom::test::source_dir() + "/experiments/scenes/" + name; }
}  // namespace

TEST(RunCli, WritesConfigFramesAndTelemetry) {
  const std::string dir = loom::test::temp_dir() + "/out";
  auto r = loom::test::run_loom("run " + scene_path("hanging_sheet.json") + " --out " + dir + " --frames 3 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json config = json::parse(loom::test::read_file(dir + "/config.json"));
  EXPECT_EQ(config["end_frame"], 3);
  EXPECT_EQ(config["frame_steps"], 8);
  EXPECT_TRUE(config["cloths"][0].contains("material"));
  for (int f = 0; f <= 3; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "/frames/%05d.obj", f);
    const std::string obj = loom::test::read_file(dir + name);
    EXPECT_NE(obj.find("\nvt "), std::string::npos) << name << " has no material coordinates";
    EXPECT_EQ(loom::test::obj_vertices(dir + name).size(), 441u) << name;
  }
  EXPECT_FALSE(fs::exists(dir + "/frames/00004.obj"));
  const auto tel = loom::test::read_telemetry(dir);
  ASSERT_EQ(tel.size(), 4u);
  for (std::size_t f = 0; f < tel.size(); ++f) {
    for (const char* key : {"frame", "time", "vertices", "faces", "wall_s", "phases", "kinetic_energy",
                            "elastic_energy", "solver_iterations"})
      EXPECT_TRUE(tel[f].contains(key)) << "frame " << f << " lacks " << key;
    EXPECT_EQ(tel[f]["frame"], static_cast<int>(f));
    EXPECT_NEAR(tel[f]["time"].get<double>(), 0.04 * f, 1e-12);
    EXPECT_EQ(tel[f]["vertices"], 441);
    EXPECT_EQ(tel[f]["faces"], 800);
    EXPECT_TRUE(tel[f]["phases"].is_object());
    if (f == 0) continue;
    // Every phase of the loop is timed, and together they account for no more than the frame.
    double sum = 0;
    for (const char* p : {"assembly", "linear_solve", "strain_limiting", "remeshing", "collisions", "separation",
                          "measurement", "output"}) {
      ASSERT_TRUE(tel[f]["phases"].contains(p)) << "frame " << f << " lacks phase " << p;
      EXPECT_GE(tel[f]["phases"][p].get<double>(), 0.0) << p;
      sum += tel[f]["phases"][p].get<double>();
    }
    EXPECT_LE(sum, tel[f]["wall_s"].get<double>() + 1e-6) << "frame " << f;
    EXPECT_GT(tel[f]["phases"]["output"].get<double>(), 0.0) << "the frame's files were written";
  }
  EXPECT_GT(tel[3]["kinetic_energy"].get<double>(), 0.0) << "the sheet should be falling into its hang";
  EXPECT_GT(tel[3]["elastic_energy"].get<double>(), 0.0);
}

TEST(RunCli, FreeFallFollowsTheBackwardEulerTrajectory) {
  const std::string dir = loom::test::temp_dir() + "/out";
  auto r = loom::test::run_loom("run " + scene_path("free_fall.json") + " --out " + dir + " --frames 5 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto start = loom::test::obj_vertices(dir + "/frames/00000.obj");
  const auto end = loom::test::obj_vertices(dir + "/frames/00005.obj");
  ASSERT_EQ(start.size(), end.size());
  ASSERT_FALSE(start.empty());
  const int n = 5 * 8;
  const double dt = 0.04 / 8, g = 9.8, t = n * dt;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const double drop = start[i].z() - end[i].z();
    EXPECT_NEAR(drop, g * dt * dt * n * (n + 1) / 2.0, 1e-5) << "vertex " << i;  // OBJ text precision
    EXPECT_NEAR(drop, 0.5 * g * t * t, 0.5 * g * dt * t + 1e-5);
    EXPECT_NEAR(start[i].x(), end[i].x(), 1e-6);
  }
}

TEST(RunCli, HardHandlesFollowTheirKeyframedMotion) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "moving.json", R"({
    "cloths": [{"sheet": {"nx": 4, "ny": 4}, "remesh": {"enabled": false}}],
    "handles": [{"cloth": 0, "vertices": [20, 24],
                 "motion": {"interpolation": "linear",
                            "keyframes": [{"time": 0.2, "translate": [0, 0, 0.5]}]}}],
    "end_frame": 5
  })");
  auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto start = loom::test::obj_vertices(dir + "/out/frames/00000.obj");
  const auto mid = loom::test::obj_vertices(dir + "/out/frames/00002.obj");   // t = 0.08: 0.4 of the way
  const auto end = loom::test::obj_vertices(dir + "/out/frames/00005.obj");   // t = 0.2: the keyframe
  for (int v : {20, 24}) {
    EXPECT_NEAR(mid[v].z() - start[v].z(), 0.5 * 0.4, 1e-6);
    EXPECT_NEAR(end[v].z() - start[v].z(), 0.5, 1e-6);
    EXPECT_NEAR(end[v].x(), start[v].x(), 1e-6);
  }
  EXPECT_LT(end[12].z(), start[12].z() + 0.5 - 1e-3) << "the free middle lags behind (and falls)";
}

TEST(RunCli, SolverFailureKeepsTheLastGoodFrameAndNamesStepAndFace) {
  const std::string dir = loom::test::temp_dir();
  // strain limits with a solver budget far too small to converge
  const std::string scene = loom::test::write_text(dir, "fail.json", R"({
    "cloths": [{"sheet": {"nx": 4, "ny": 4},
                "transform": {"rotate_axis": [1, 0, 0], "rotate_deg": 90},
                "material": {"k0": 20, "k2": 20, "k1": 2, "k3": 5,
                             "strain_limits": {"enabled": true, "min": 0.99, "max": 1.01}},
                "remesh": {"enabled": false}}],
    "handles": [{"cloth": 0, "vertices": [20, 24]}],
    "solver": {"outer_iterations": 1, "inner_iterations": 1, "tolerance": 1e-12},
    "end_frame": 20
  })");
  auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("strain limiting did not converge"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("step "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("face "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/out/frames/00000.obj"));
  EXPECT_TRUE(fs::exists(dir + "/out/last_good.obj"));
  EXPECT_TRUE(fs::exists(dir + "/out/error.txt"));
  EXPECT_EQ(loom::test::obj_vertices(dir + "/out/last_good.obj").size(), 25u);
  for (const auto& p : loom::test::obj_vertices(dir + "/out/last_good.obj")) EXPECT_TRUE(p.allFinite());
}

TEST(RunCli, BadArgumentsAndHandlesAreClearErrors) {
  const std::string dir = loom::test::temp_dir();
  auto r = loom::test::run_loom("run " + scene_path("hanging_sheet.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("usage: loom run"), std::string::npos) << r.out;
  r = loom::test::run_loom("run " + scene_path("hanging_sheet.json") + " --out " + dir + " --frame 3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown option '--frame'"), std::string::npos) << r.out;
  const std::string empty_handle = loom::test::write_text(dir, "h.json", R"({
    "cloths": [{"sheet": {"nx": 2, "ny": 2}}],
    "handles": [{"cloth": 0, "region": {"min": [5, 5], "max": [6, 6]}}]
  })");
  r = loom::test::run_loom("run " + empty_handle + " --out " + dir + "/o");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("handles[0]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("selects no vertex"), std::string::npos) << r.out;
  const std::string bad_id = loom::test::write_text(dir, "id.json", R"({
    "cloths": [{"sheet": {"nx": 2, "ny": 2}}],
    "handles": [{"cloth": 0, "vertices": [3, 9]}]
  })");
  r = loom::test::run_loom("run " + bad_id + " --out " + dir + "/o");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("handles[0].vertices[1]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("out of range"), std::string::npos) << r.out;
}

TEST(RunCli, SummaryReportsPeakMemoryAndCpuUtilisation) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "s.json", R"({
    "cloths": [{"sheet": {"nx": 6, "ny": 6}, "remesh": {"enabled": false}}],
    "handles": [{"vertices": [0]}], "end_frame": 3})");
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json s = json::parse(loom::test::read_file(dir + "/out/summary.json"));
  // A process of Loom's size holds a few MiB at least and far less than the machine.
  EXPECT_GT(s["peak_rss_mib"].get<double>(), 1.0);
  EXPECT_LT(s["peak_rss_mib"].get<double>(), 4096.0);
  // CPU time over wall time: positive, and not above the cores the process can use (plus rounding).
  EXPECT_GT(s["cpu_utilisation"].get<double>(), 0.0);
  EXPECT_LT(s["cpu_utilisation"].get<double>(), 64.0);
  EXPECT_GE(s["process_wall_s"].get<double>(), s["wall_s"].get<double>());
}
