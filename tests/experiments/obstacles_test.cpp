// Scene obstacles: placed by their transform, moved by keyframes, written per frame.
#include <gtest/gtest.h>

#include <filesystem>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/obstacles.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::experiments;

namespace {
Scene scene_with_box(const std::string& dir, const std::string& motion) {
  // a closed, outward-facing tetrahedron (obstacles must be closed)
  test::write_text(dir, "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  std::string scene = R"({"cloths": [{"sheet": {}}], "obstacles": [{"mesh": "tet.obj",
      "transform": {"translate": [0, 0, 1], "scale": 2}, "motion": )" + motion + "}]}";
  return load_scene(test::write_text(dir, "scene.json", scene));
}
}  // namespace

TEST(Obstacles, TransformAndLinearMotion) {
  std::string dir = test::temp_dir();
  Scene s = scene_with_box(dir, R"({"interpolation": "linear", "keyframes": [{"time": 0}, {"time": 2, "translate": [4, 0, 0]}]})");
  Obstacles obs(s);
  ASSERT_EQ(obs.size(), 1);
  EXPECT_TRUE(obs.moving(0));
  core::MatX3 x0 = obs.positions(0, 0.0);
  EXPECT_EQ(x0.row(1), Eigen::RowVector3d(2, 0, 1));  // scaled, then translated
  core::MatX3 x1 = obs.positions(0, 1.0);
  EXPECT_NEAR(x1(1, 0), 4.0, 1e-12);  // halfway along 4 m
  core::MatX3 v = obs.velocities(0, 0.5, 1.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(v(i, 0), 2.0, 1e-12);
  EXPECT_EQ(obs.positions(0, 9.0).row(0), Eigen::RowVector3d(4, 0, 1));  // holds the last pose
}

TEST(Obstacles, RotationAboutAxisKeepsDistances) {
  std::string dir = test::temp_dir();
  Scene s = scene_with_box(dir, R"({"keyframes": [{"time": 1, "rotate_axis": [0, 0, 1], "rotate_deg": 90}]})");
  Obstacles obs(s);
  core::MatX3 a = obs.positions(0, 0.0), b = obs.positions(0, 1.0);
  EXPECT_NEAR(b(1, 0), 0.0, 1e-12);  // (2, 0, 1) turned a quarter about z
  EXPECT_NEAR(b(1, 1), 2.0, 1e-12);
  for (double t : {0.1, 0.37, 0.8}) {
    core::MatX3 c = obs.positions(0, t);
    EXPECT_NEAR((c.row(1) - c.row(2)).norm(), (a.row(1) - a.row(2)).norm(), 1e-12);
  }
}

TEST(Obstacles, FramesAreWrittenAndReadable) {
  std::string dir = test::temp_dir();
  Scene s = scene_with_box(dir, R"({"keyframes": []})");
  Obstacles obs(s);
  std::filesystem::create_directories(dir + "/frames");
  obs.write_frame(dir, 7, 0.0);
  core::ObjReadOptions opt;
  opt.material = false;
  auto soup = core::read_obj_soup(dir + "/frames/obstacle_0_00007.obj", opt);
  EXPECT_EQ(soup.x.size(), 4u);
  EXPECT_EQ(soup.tris.size(), 4u);
}

TEST(Obstacles, MalformedMeshNamesFileAndLine) {
  std::string dir = test::temp_dir();
  test::write_text(dir, "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  Scene s = load_scene(test::write_text(dir, "scene.json", R"({"cloths": [{"sheet": {}}], "obstacles": [{"mesh": "bad.obj"}]})"));
  try {
    Obstacles obs(s);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(Obstacles, OpenOrNonManifoldMeshesAreRefusedNamingTheEdge) {
  std::string dir = test::temp_dir();
  test::write_text(dir, "open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
  Scene s = load_scene(test::write_text(dir, "scene.json", R"({"cloths": [{"sheet": {}}], "obstacles": [{"mesh": "open.obj"}]})"));
  try {
    Obstacles obs(s);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.key_path(), "obstacles[0].mesh");
    EXPECT_NE(m.find("open.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("the obstacle is open: edge 1-2"), std::string::npos) << m;
    EXPECT_NE(m.find("open.obj:2"), std::string::npos) << m;  // the vertex's line
    EXPECT_NE(m.find("3 boundary edges in all"), std::string::npos) << m;
  }
  // a fin: a third face on one edge of the tetrahedron
  test::write_text(dir, "fin.obj",
                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 2 3 5\n");
  s = load_scene(test::write_text(dir, "scene2.json", R"({"cloths": [{"sheet": {}}], "obstacles": [{"mesh": "fin.obj"}]})"));
  try {
    Obstacles obs(s);
    FAIL();
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not a manifold surface: edge 1-2"), std::string::npos) << m;
    EXPECT_NE(m.find("shared by 3 faces"), std::string::npos) << m;
  }
}
