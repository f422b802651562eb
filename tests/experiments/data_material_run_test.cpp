// `loom run` with a data-driven material (ARCSIM_FORMAT.md §8): `"material": {"data": ...}` in
// Loom's scene format, resolved against the scene's folder, runs a few frames with both the exact
// and ARCSim's frozen-stiffness force; a missing material file is refused with the key and path.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

using loom::core::json;

namespace {

std::string scene_text(const std::string& material) {
  return R"({
    "cloths": [{"sheet": {"width": 0.2, "height": 0.2, "nx": 3, "ny": 3},
                "transform": {"rotate_axis": [1, 0, 0], "rotate_deg": 90},
                "material": )" + material + R"(,
                "remesh": {"enabled": false}}],
    "handles": [{"cloth": 0, "region": {"min": [-0.001, 0.199], "max": [0.201, 0.201]}}],
    "end_frame": 3
  })";
}
}  // namespace

TEST(DataMaterialRun, SceneWithAMaterialFileRunsAFewFrames) {
  const std::string dir = loom::test::temp_dir();
  // the material sits next to the scene: `data` is relative to the scene's folder
  loom::test::write_text(dir, "synthetic.json", loom::test::read_file(loom::test::source_dir() + "/tests/data/materials/synthetic.json"));
  for (const char* derivative : {"true", "false"}) {
    const std::string scene = loom::test::write_text(
        dir, std::string("hang_") + derivative + ".json",
        scene_text(std::string(R"({"data": "synthetic.json", "thicken": 2, "stiffness_derivative": )") + derivative + "}"));
    const std::string out = dir + "/out_" + derivative;
    const auto r = loom::test::run_loom("run " + scene + " --out " + out + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const json summary = json::parse(loom::test::read_file(out + "/summary.json"));
    EXPECT_EQ(summary.at("status"), "completed");
    EXPECT_EQ(summary.at("frames"), 3);  // simulated frames (frame 0 is the initial state)
    std::ifstream tel(out + "/telemetry.jsonl");
    int frames = 0;
    double last_elastic = 0;
    for (std::string line; std::getline(tel, line); ++frames) last_elastic = json::parse(line).at("elastic_energy").get<double>();
    EXPECT_EQ(frames, 4);
    EXPECT_TRUE(std::isfinite(last_elastic));
    EXPECT_GT(last_elastic, 0.0) << "the hanging sheet stretches under gravity";
    // the resolved configuration keeps the material keys
    const json config = json::parse(loom::test::read_file(out + "/config.json"));
    EXPECT_EQ(config.at("cloths")[0].at("material").at("data"), "synthetic.json");
    EXPECT_EQ(config.at("cloths")[0].at("material").at("thicken"), 2.0);
  }
}

TEST(DataMaterialRun, MissingMaterialFileIsRefusedWithKeyAndPath) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "missing.json", scene_text(R"({"data": "no_such_material.json"})"));
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("cloths[0].material.data"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no_such_material.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not found"), std::string::npos) << r.out;
}
