// The paper's own experiment (experiments/scenes/sphere_sweep.json) at reduced resolution
// (size_min 3 cm instead of 1 cm), run through the sphere's first sweep to its far point
// (frame 75): the sphere pushes the hanging sheet, the sheet slides off it and is left behind.
// Every frame: invariants kept, no penetration, stretch within the bounds.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

using loom::core::json;

TEST(SphereSweep, ReducedResolutionThroughTheFirstSweep) {
  const std::string scenes = loom::test::source_dir() + "/experiments/scenes";
  std::ifstream in(scenes + "/sphere_sweep.json");
  json scene = json::parse(in);
  scene["cloths"][0]["remesh"]["sizing"]["size_min"] = 0.03;
  scene["obstacles"][0]["mesh"] = scenes + "/meshes/sphere.obj";
  scene["end_frame"] = 75;
  const std::string dir = loom::test::temp_dir();
  const std::string path = loom::test::write_text(dir, "sweep.json", scene.dump(2));
  const auto r = loom::test::run_loom("run " + path + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream tin(dir + "/out/telemetry.jsonl");
  int frames = 0;
  long obstacle_pairs = 0;
  for (std::string line; std::getline(tin, line); ++frames) {
    const json t = json::parse(line);
    EXPECT_TRUE(t.value("invariants_ok", false)) << "frame " << t["frame"];
    EXPECT_EQ(t.value("penetrations", -1), 0) << "frame " << t["frame"];
    EXPECT_LE(t["max_stretch"].get<double>(), 2.0) << "frame " << t["frame"];
    EXPECT_LE(t["max_stretch_p99"].get<double>(), 1.4) << "frame " << t["frame"];
    obstacle_pairs += t.value("proximity_pairs_obstacle", 0L);
  }
  EXPECT_EQ(frames, 76);
  EXPECT_GT(obstacle_pairs, 1000) << "the sphere pushed the sheet";
  // Frame 75: the sphere at its far point (y = -1.5); the sheet left behind, every vertex more
  // than 0.5 m from the sphere's centre.
  double nearest = INFINITY;
  for (const auto& p : loom::test::obj_vertices(dir + "/out/frames/00075.obj"))
    nearest = std::min(nearest, (p - Eigen::Vector3d(0, -1.5, 0)).norm());
  EXPECT_GT(nearest, 0.5);
}
