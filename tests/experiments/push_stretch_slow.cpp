// Contact stretch peaks over a family of runs, not one: the sphere-push scene (push_scene.hpp) at
// seven finest sizes around RunAdaptive's, with the quality passes off and on. Single runs hid
// the failure this sweep shows: flips and collapses across a fold the sizing field could not
// resolve (a flipped quad compressed to 0.53, then a one-step velocity of 122 m/s and a max
// stretch of 3.2 at size_min 0.022). With the remesher's world-deviation bounds every run stays
// below RunAdaptive's 1.5 (1.35 at worst, from a contact iteration that overshoots:
// integrator.contact_trust_region).
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <utility>

#include "loom/core/params_io.hpp"
#include "push_scene.hpp"
#include "test_support.hpp"

using loom::core::json;

TEST(PushStretch, NoStretchPeaksAcrossFinestSizesWithAndWithoutTheQualityPasses) {
  const std::string dir = loom::test::temp_dir();
  double worst = 0;
  std::string worst_run;
  for (const double size_min : {0.018, 0.019, 0.02, 0.021, 0.022, 0.023, 0.024})
    for (const auto& [passes, improve] : {std::pair{"off", R"({"dynamic": false})"}, {"on", R"({"dynamic": true})"}}) {
      const std::string name = std::to_string(size_min) + "_" + passes;
      const std::string scene = loom::test::write_text(dir, name + ".json", loom::test::push_scene(size_min, improve));
      const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/" + name + " --quiet");
      ASSERT_EQ(r.exit_code, 0) << name << ": " << r.out;
      std::ifstream in(dir + "/" + name + "/telemetry.jsonl");
      int frames = 0;
      for (std::string line; std::getline(in, line); ++frames) {
        const json t = json::parse(line);
        EXPECT_TRUE(t.value("invariants_ok", false)) << name << " frame " << t["frame"];
        EXPECT_EQ(t.value("penetrations", -1), 0) << name << " frame " << t["frame"];
        const double s = t["max_stretch"].get<double>();
        EXPECT_LT(s, 1.5) << name << " frame " << t["frame"];
        if (s > worst) {
          worst = s;
          worst_run = name + " frame " + std::to_string(t["frame"].get<int>());
        }
      }
      EXPECT_EQ(frames, 9) << name;
    }
  std::cout << "largest max_stretch " << worst << " (" << worst_run << ")\n";
}
