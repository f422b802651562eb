// A run never aborts: every condition that input or the simulation can cause inside a run (a
// non-finite sizing field, a remesh that cannot finish, separation that does not converge, a
// linear solve that fails, a non-finite state) ends it with exit code 1, a message naming
// frame, step and element, DIR/error.txt, DIR/last_good.obj (finite) and a DIR/summary.json
// whose status is "failed". Each test makes one such condition happen.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;

namespace {

// Runs `scene` (JSON text) and checks the failure files; `parts` must all appear in the message,
// in error.txt and in the summary's error.
void expect_failed_run(const std::string& scene_text, const std::vector<std::string>& parts) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "scene.json", scene_text);
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  const std::string error = loom::test::read_file(dir + "/out/error.txt");
  for (const auto& p : parts) {
    EXPECT_NE(r.out.find(p), std::string::npos) << "message lacks '" << p << "': " << r.out;
    EXPECT_NE(error.find(p), std::string::npos) << "error.txt lacks '" << p << "': " << error;
  }
  ASSERT_TRUE(fs::exists(dir + "/out/last_good.obj")) << r.out;
  std::ifstream in(dir + "/out/last_good.obj");
  int vertices = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("v ", 0) == 0) {
      std::istringstream ss(line.substr(2));
      Eigen::Vector3d p;
      ss >> p.x() >> p.y() >> p.z();
      EXPECT_TRUE(p.allFinite()) << line;
      ++vertices;
    }
  EXPECT_GT(vertices, 0);
  ASSERT_TRUE(fs::exists(dir + "/out/summary.json"));
  const json summary = json::parse(loom::test::read_file(dir + "/out/summary.json"));
  EXPECT_EQ(summary.value("status", ""), "failed");
  for (const auto& p : parts) EXPECT_NE(summary.value("error", "").find(p), std::string::npos) << summary.dump();
}
}  // namespace

TEST(RunFailure, NonFiniteSizingFieldIsAnErrorWithFace) {
  // World positions near 1e154 m: the sizing tensors overflow at start-up remeshing, though the
  // faces' areas (0.25 scale^2) still fit a double (larger ones are refused when the mesh is read).
  expect_failed_run(R"({
    "cloths": [{"sheet": {"nx": 2, "ny": 2}, "transform": {"scale": 2e154}}],
    "collision": {"enabled": false}, "end_frame": 2
  })", {"start-up remeshing failed", "sizing field", "not finite", "face "});
}

TEST(RunFailure, RemeshThatCannotFinishIsAnError) {
  // A two-triangle sheet needs several split rounds to reach size_max 0.05; one is allowed.
  expect_failed_run(R"({
    "cloths": [{"sheet": {"nx": 1, "ny": 1},
                "remesh": {"split_rounds_max": 1, "sizing": {"size_max": 0.05, "size_min": 0.01}}}],
    "collision": {"enabled": false}, "end_frame": 2
  })", {"did not finish", "edges are still longer than 1", "split_rounds_max"});
}

TEST(RunFailure, SeparationThatDoesNotConvergeIsAnError) {
  // A sheet cutting through the middle of a sphere, with one separation round and an
  // augmented-Lagrangian budget far too small to push it out.
  const std::string sphere = loom::test::source_dir() + "/experiments/scenes/meshes/sphere.obj";
  expect_failed_run(R"({
    "cloths": [{"sheet": {"nx": 8, "ny": 8}, "transform": {"translate": [-0.5, -0.5, 0]},
                "remesh": {"sizing": {"size_min": 0.05, "size_max": 0.2}}}],
    "obstacles": [{"mesh": ")" + sphere + R"("}],
    "solver": {"outer_iterations": 1, "inner_iterations": 1},
    "collision": {"separation_rounds": 1, "separation_rollback": false}, "end_frame": 2
  })", {"start-up remeshing failed", "separation", "did not converge", "face "});
}

TEST(RunFailure, LinearSolverFailureNamesFrameAndStep) {
  expect_failed_run(R"({
    "cloths": [{"sheet": {"nx": 6, "ny": 6}, "remesh": {"enabled": false}}],
    "handles": [{"cloth": 0, "vertices": [42, 48]}],
    "integrator": {"linear_solver": "cg", "cg_max_iterations": 1, "cg_tolerance": 1e-14},
    "collision": {"dt_halvings": 1}, "end_frame": 3
  })", {"simulation failed", "frame 1", "step ", "CG did not converge"});
}

TEST(RunFailure, NonFiniteStateNamesTheElement) {
  // 1e308 m/s: the first step's positions overflow.
  expect_failed_run(R"({
    "cloths": [{"sheet": {"nx": 3, "ny": 3}, "velocity": [1e308, 1e308, 0], "remesh": {"enabled": false}}],
    "collision": {"enabled": false, "dt_halvings": 0}, "end_frame": 2
  })", {"frame 1", "step 0", "not finite", "face 0"});
}

TEST(RunFailure, ImpactZonesThatDoNotConvergeNameTheVertex) {
  // A sheet through a sphere with remeshing off (no start-up separation) and a zone solver
  // budget far too small: the first step's impact zones cannot make it collision free.
  const std::string sphere = loom::test::source_dir() + "/experiments/scenes/meshes/sphere.obj";
  expect_failed_run(R"({
    "cloths": [{"sheet": {"nx": 8, "ny": 8}, "transform": {"translate": [-0.5, -0.5, 0]},
                "remesh": {"enabled": false}}],
    "obstacles": [{"mesh": ")" + sphere + R"(", "motion": {"keyframes": [{"time": 1, "translate": [0, 0, 0.5]}]}}],
    "solver": {"outer_iterations": 1, "inner_iterations": 1},
    "collision": {"impact_zone_rounds": 3, "dt_halvings": 0}, "end_frame": 2
  })", {"frame 1", "step ", "impact zones did not converge", "at vertex "});
}

TEST(RunFailure, ACompletedRunSaysSo) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "ok.json", R"({
    "cloths": [{"sheet": {"nx": 3, "ny": 3}, "remesh": {"enabled": false}}],
    "collision": {"enabled": false}, "end_frame": 2
  })");
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json summary = json::parse(loom::test::read_file(dir + "/out/summary.json"));
  EXPECT_EQ(summary.value("status", ""), "completed");
  EXPECT_FALSE(summary.contains("error"));
  EXPECT_FALSE(fs::exists(dir + "/out/error.txt"));
}
