// Garments through `loom run` (issue 14): the shipped skirt (two panels sewn along both sides)
// dropped on a sphere. The physics acts on world nodes, so both sides of a seam are one point:
// every frame keeps the invariants (the seam checks included: partners at one world point,
// every sewn edge with its partner), ends without penetrations, and writes a seamed OBJ that
// `loom check` accepts with its seams; the remesher refines along the seams; a run stopped and
// resumed ends bit for bit like one that never stopped.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

using loom::core::json;

namespace {

std::string frame(const std::string& dir, int f) {
  char name[32];
  std::snprintf(name, sizeof name, "/frames/%05d.obj", f);
  return dir + name;
}

std::string skirt_scene() {
  const std::string meshes = loom::test::source_dir() + "/experiments/scenes/meshes/";
  return R"({
    "cloths": [{"mesh": ")" + meshes + R"(skirt.obj", "transform": {"translate": [0, 0, -0.1]},
                "remesh": {"sizing": {"size_min": 0.02, "size_max": 0.1}}}],
    "obstacles": [{"mesh": ")" + meshes + R"(sphere.obj", "transform": {"scale": 0.4}}],
    "frame_time": 0.04, "frame_steps": 4, "end_frame": 6
  })";
}

}  // namespace

TEST(RunSeams, TheSkirtStaysSewnAndCollisionFree) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "skirt.json", skirt_scene());
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto tel = loom::test::read_telemetry(dir + "/out");
  ASSERT_EQ(tel.size(), 7u);
  long sewn_first = -1, sewn_last = -1;
  for (const auto& t : tel) {
    const int f = t["frame"].get<int>();
    EXPECT_TRUE(t.value("invariants_ok", false)) << "frame " << f << ": " << t.dump();
    EXPECT_EQ(t.value("penetrations", -1), 0) << "frame " << f;
    EXPECT_LT(t["max_stretch"].get<double>(), 1.2) << "frame " << f;
    EXPECT_EQ(t.value("seam_gap_max", -1.0), 0.0) << "frame " << f << ": both sides of a seam at one world point";
    EXPECT_GT(t.value("sewn_edges", 0L), 0) << "frame " << f;
    const auto check = loom::test::run_loom("check " + frame(dir + "/out", f) + " --json");
    ASSERT_EQ(check.exit_code, 0) << check.out;
    const json j = json::parse(check.out);
    const long sewn = j["stats"]["sewn_edges"].get<long>();
    if (f == 0) sewn_first = sewn;
    sewn_last = sewn;
    // one `v` per world point: fewer than the material vertices
    EXPECT_LT(j["stats"]["world_nodes"].get<long>(), j["stats"]["vertices"].get<long>());
  }
  EXPECT_GT(sewn_first, 8) << "the first remesh refined along the seams (8 sewn edges in the file)";
  EXPECT_GT(sewn_last, 0);
}

TEST(RunSeams, AResumedRunEndsBitForBitLikeAStraightOne) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "skirt.json", skirt_scene());
  ASSERT_EQ(loom::test::run_loom("run " + scene + " --out " + dir + "/straight --quiet").exit_code, 0);
  ASSERT_EQ(loom::test::run_loom("run " + scene + " --out " + dir + "/parts --frames 3 --quiet").exit_code, 0);
  const auto resumed = loom::test::run_loom("run " + scene + " --out " + dir + "/parts --quiet --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
  for (int f = 0; f <= 6; ++f)
    EXPECT_EQ(loom::test::read_file(frame(dir + "/straight", f)), loom::test::read_file(frame(dir + "/parts", f))) << "frame " << f;
}

// The shipped shirt (sewn at the sides and the shoulders, open armholes and neck) on its box
// torso: a few frames keep the seams and the invariants, without penetrations.
TEST(RunSeams, TheShirtHangsOnItsTorsoSewn) {
  const std::string dir = loom::test::temp_dir();
  const auto r = loom::test::run_loom("run " + loom::test::source_dir() + "/experiments/scenes/shirt.json --out " + dir +
                                      "/out --quiet --frames 3");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& t : loom::test::read_telemetry(dir + "/out")) {
    EXPECT_TRUE(t.value("invariants_ok", false)) << t.dump();
    EXPECT_EQ(t.value("penetrations", -1), 0);
  }
  const auto check = loom::test::run_loom("check " + frame(dir + "/out", 3) + " --json");
  ASSERT_EQ(check.exit_code, 0) << check.out;
  EXPECT_GE(json::parse(check.out)["stats"]["sewn_edges"].get<long>(), 22) << "the file's 22 sewn edges, refined";
}
