// ARCSim scenes through the command line: `loom run` recognises and runs them (one line says
// so), `loom convert` writes a Loom scene whose run is bit-identical, unsupported features stop
// the run with their name unless --ignore-unsupported, and a released, fading, relative handle
// behaves as ARCSim's.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

using loom::core::json;
using loom::test::run_loom;
namespace fs = std::filesystem;

namespace {
std::string examples() { return loom::test::source_dir() + "/experiments/arcsim"; }
}  // namespace

TEST(ArcsimRun, RunsAnArcsimSceneAndConvertsItBitIdentically) {
  const std::string dir = loom::test::temp_dir();
  const std::string conf = examples() + "/conf/square.json";
  const auto a = run_loom("run " + conf + " --out " + dir + "/a --frames 4 --quiet");
  ASSERT_EQ(a.exit_code, 0) << a.out;
  EXPECT_NE(a.out.find("is an ARCSim scene"), std::string::npos) << a.out;
  const json config = json::parse(loom::test::read_file(dir + "/a/config.json"));
  EXPECT_EQ(config["imported_from"]["format"], "arcsim");

  const auto c = run_loom("convert " + conf + " -o " + dir + "/converted/square.json");
  ASSERT_EQ(c.exit_code, 0) << c.out;
  const json loom_scene = json::parse(loom::test::read_file(dir + "/converted/square.json"));
  EXPECT_EQ(loom_scene["cloths"][0]["obj_dialect"], "arcsim");
  EXPECT_FALSE(fs::path(loom_scene["cloths"][0]["mesh"].get<std::string>()).is_absolute());
  const auto b = run_loom("run " + dir + "/converted/square.json --out " + dir + "/b --frames 4 --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.out;
  EXPECT_EQ(b.out.find("ARCSim"), std::string::npos) << b.out;  // read as Loom's own format
  int compared = 0;
  for (const auto& e : fs::directory_iterator(dir + "/a/frames")) {
    const std::string name = e.path().filename().string();
    ASSERT_TRUE(fs::exists(dir + "/b/frames/" + name)) << name;
    EXPECT_EQ(loom::test::read_file(e.path().string()), loom::test::read_file(dir + "/b/frames/" + name)) << name << " differs";
    ++compared;
  }
  EXPECT_GE(compared, 5 * 2);  // 5 cloth frames and 5 obstacle frames
}

TEST(ArcsimRun, HandleMotionIsRelativeToItsActivationPose) {
  // square.json: corners 2 and 3 follow motion 0 (0 at t = 0, +0.5 m in z at t = 1 s), starting
  // where they are; at frame 25 (t = 1 s) they are close to 0.5 m above their start.
  const std::string dir = loom::test::temp_dir();
  const auto r = run_loom("run " + examples() + "/conf/square.json --out " + dir + "/r --frames 25 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto corner_z = [&](const std::string& frame) {
    double best = -1e9;
    for (const Eigen::Vector3d& p : loom::test::obj_vertices(dir + "/r/frames/" + frame)) best = std::max(best, p.z());
    return best;
  };
  const double z0 = corner_z("00000.obj"), z25 = corner_z("00025.obj");
  EXPECT_NEAR(z0, 0.3, 1e-12);
  EXPECT_NEAR(z25 - z0, 0.5, 0.02);  // soft springs of 1e3 N/m lag a little
}

TEST(ArcsimRun, UnsupportedFeatureStopsTheRunUnlessIgnored) {
  const std::string dir = loom::test::temp_dir();
  fs::create_directories(dir + "/conf");
  fs::copy(examples() + "/meshes", dir + "/meshes", fs::copy_options::recursive);
  fs::copy(examples() + "/materials", dir + "/materials", fs::copy_options::recursive);
  std::string text = loom::test::read_file(examples() + "/conf/square.json");
  const std::string what = "\"materials\": [{\"data\": \"materials/knit.json\"}]";
  text.replace(text.find(what), what.size(), "\"materials\": [{\"data\": \"materials/knit.json\", \"yield_curv\": 40}]");
  std::ofstream(dir + "/conf/plastic.json") << text;
  const auto r = run_loom("run " + dir + "/conf/plastic.json --out " + dir + "/o --frames 1 --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cloths[0].materials[0].yield_curv: plasticity (`yield_curv`) is not supported yet"),
            std::string::npos)
      << r.out;
  const auto g = run_loom("run " + dir + "/conf/plastic.json --out " + dir + "/g --frames 1 --quiet --ignore-unsupported");
  ASSERT_EQ(g.exit_code, 0) << g.out;
  const json config = json::parse(loom::test::read_file(dir + "/g/config.json"));
  ASSERT_EQ(config["imported_from"]["ignored"].size(), 1u);
  EXPECT_NE(config["imported_from"]["ignored"][0].get<std::string>().find("yield_curv"), std::string::npos);
  // --format loom reads it as a Loom scene: Loom's strict reader names the first unknown key.
  const auto l = run_loom("run " + dir + "/conf/plastic.json --out " + dir + "/l --frames 1 --quiet --format loom");
  EXPECT_NE(l.exit_code, 0);
}
