// The whole adaptive loop with obstacles and handles (loom run with remeshing on): a small sheet
// hanging from soft handles is pushed by a moving sphere; every frame keeps the invariants, ends
// without penetrations and remeshes; the handles' vertices (soft ones too) survive every remesh;
// a handle with an end_time lets go of its vertices.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "push_scene.hpp"
#include "test_support.hpp"

using loom::core::json;

namespace {
// World position by material coordinate (vt) of an OBJ frame.
std::map<std::pair<double, double>, Eigen::Vector3d> by_material_point(const std::string& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> v;
  std::vector<std::pair<double, double>> vt;
  std::map<std::pair<double, double>, Eigen::Vector3d> out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      ss >> p.x() >> p.y() >> p.z();
      v.push_back(p);
    } else if (tag == "vt") {
      double a, b;
      ss >> a >> b;
      vt.push_back({a, b});
    } else if (tag == "f") {
      for (std::string c; ss >> c;) {
        const auto slash = c.find('/');
        out[vt[std::stoi(c.substr(slash + 1)) - 1]] = v[std::stoi(c.substr(0, slash)) - 1];
      }
    }
  }
  return out;
}
std::string frame(const std::string& dir, int f) {
  char name[32];
  std::snprintf(name, sizeof name, "/frames/%05d.obj", f);
  return dir + name;
}
const std::string kSphere = loom::test::source_dir() + "/experiments/scenes/meshes/sphere.obj";
}  // namespace

TEST(RunAdaptive, MovingObstacleRemeshedEveryFrameWithoutPenetration) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "push.json", loom::test::push_scene(0.02));
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto tel = loom::test::read_telemetry(dir + "/out");
  ASSERT_EQ(tel.size(), 9u);
  long splits = 0, collapses = 0, obstacle_pairs = 0;
  for (const auto& t : tel) {
    EXPECT_TRUE(t.value("invariants_ok", false)) << "frame " << t["frame"] << ": " << t.dump();
    EXPECT_EQ(t.value("penetrations", -1), 0) << "frame " << t["frame"];
    EXPECT_LT(t["max_stretch"].get<double>(), 1.5) << "frame " << t["frame"];
    splits += t.value("splits", 0L);
    collapses += t.value("collapses", 0L);
    obstacle_pairs += t.value("proximity_pairs_obstacle", 0L);
  }
  EXPECT_GT(splits, 0) << "remeshing refined";
  EXPECT_GT(obstacle_pairs, 0) << "the sphere reached the sheet";
  EXPECT_GT(tel.back()["vertices"].get<int>(), tel.front()["vertices"].get<int>() / 2);
  // The soft handles' corner vertices are still there, at their material points.
  const auto last = by_material_point(frame(dir + "/out", 8));
  EXPECT_TRUE(last.count({0.0, 0.4})) << "soft handle vertex removed by remeshing";
  EXPECT_TRUE(last.count({0.4, 0.4})) << "soft handle vertex removed by remeshing";
  // The sheet was pushed: its middle moved towards -y, with the sphere.
  double pushed = 0;
  for (const auto& [u, x] : last) pushed = std::min(pushed, x.y());
  EXPECT_LT(pushed, -0.05);
}

TEST(RunAdaptive, HandleEndTimeReleasesItsVertices) {
  const std::string dir = loom::test::temp_dir();
  // Two hard corner handles of a horizontal sheet; the second lets go at 0.1 s.
  const std::string scene = loom::test::write_text(dir, "release.json", R"({
    "cloths": [{"sheet": {"width": 0.5, "height": 0.5, "nx": 4, "ny": 4},
                "remesh": {"sizing": {"size_min": 0.03, "size_max": 0.2}}}],
    "handles": [{"cloth": 0, "region": {"min": [-0.001, 0.499], "max": [0.001, 0.501]}},
                {"cloth": 0, "region": {"min": [0.499, 0.499], "max": [0.501, 0.501]}, "end_time": 0.1}],
    "collision": {"enabled": false}, "end_frame": 8
  })");
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto start = by_material_point(frame(dir + "/out", 0));
  const auto before = by_material_point(frame(dir + "/out", 2));  // t = 0.08: still held
  const auto after = by_material_point(frame(dir + "/out", 8));   // t = 0.32: released at 0.1 s
  ASSERT_TRUE(start.count({0.5, 0.5}) && before.count({0.5, 0.5}));
  EXPECT_EQ(before.at({0.5, 0.5}), start.at({0.5, 0.5})) << "held until end_time";
  EXPECT_EQ(after.at({0.0, 0.5}), start.at({0.0, 0.5})) << "the other handle holds on";
  // the released corner falls (its vertex may since have been remeshed away: look at the corner
  // region, u within 0.1 of it)
  int near_corner = 0;
  for (const auto& [u, x] : after)
    if (u.first > 0.4 && u.second > 0.4) {
      ++near_corner;
      EXPECT_LT(x.z(), start.at({0.5, 0.5}).z() - 0.05) << "u (" << u.first << ", " << u.second << ") still held";
    }
  EXPECT_GT(near_corner, 0);
  for (const auto& t : loom::test::read_telemetry(dir + "/out")) EXPECT_TRUE(t.value("invariants_ok", false)) << t.dump();
}

TEST(RunAdaptive, RunsAreReproducible) {
  // The same scene twice: identical frames (bit for bit) and identical telemetry but for times.
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "push.json", R"({
    "cloths": [{"sheet": {"width": 0.4, "height": 0.4, "nx": 2, "ny": 2},
                "transform": {"rotate_axis": [1, 0, 0], "rotate_deg": 90, "translate": [-0.2, 0, -0.2]},
                "remesh": {"sizing": {"size_min": 0.03, "size_max": 0.1}}}],
    "handles": [{"cloth": 0, "region": {"min": [-0.001, 0.399], "max": [0.401, 0.401]}}],
    "obstacles": [{"mesh": ")" + kSphere + R"(", "transform": {"scale": 0.1, "translate": [0, 0.08, 0]},
                   "motion": {"keyframes": [{"time": 0.0, "translate": [0, 0, 0]}, {"time": 0.4, "translate": [0, -0.4, 0]}]}}],
    "end_frame": 5
  })");
  for (const char* out : {"/a", "/b"}) {
    const auto r = loom::test::run_loom("run " + scene + " --out " + dir + out + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  for (int f = 0; f <= 5; ++f) {
    std::ifstream a(frame(dir + "/a", f)), b(frame(dir + "/b", f));
    std::stringstream sa, sb;
    sa << a.rdbuf(), sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << "frame " << f;
  }
  auto ta = loom::test::read_telemetry(dir + "/a"), tb = loom::test::read_telemetry(dir + "/b");
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t i = 0; i < ta.size(); ++i) {
    for (auto* t : {&ta[i], &tb[i]}) t->erase("wall_s"), t->erase("phases"), t->erase("collision_seconds"), t->erase("improve_s");
    EXPECT_EQ(ta[i], tb[i]) << "frame " << i;
  }
}

