// A sheet remeshed finer than the proximity distance (7 mm edges against 2 x 5 mm) dropped onto a
// sphere: with the edge-pair normal test (collision.self_edge_pair_normal_cosine, default) its
// nearly parallel neighbouring edges feel no self repulsion and it drapes unstretched; with the
// test off (0) the same run stretches (the in-plane pairs push neighbours apart), which is what
// the test guards against.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "test_support.hpp"

namespace {

std::string fine_sheet(double cosine) {
  std::ostringstream s;
  s << R"({"cloths": [{"sheet": {"width": 0.3, "height": 0.3, "nx": 1, "ny": 1},
                       "transform": {"translate": [-0.15, -0.15, 0.51]},
                       "remesh": {"sizing": {"size_min": 0.007, "size_max": 0.007}}}],
           "obstacles": [{"mesh": ")"
    << loom::test::source_dir() << R"(/experiments/scenes/meshes/sphere.obj"}],
           "end_frame": 2, "collision": {"self_edge_pair_normal_cosine": )"
    << cosine << "}}";
  return s.str();
}

struct Outcome {
  double max_stretch = 0, elastic_energy = 0;
  long self_pairs = 0;
};

Outcome run(double cosine) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "fine.json", fine_sheet(cosine));
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  Outcome o;
  for (const auto& t : loom::test::read_telemetry(dir + "/out")) {
    EXPECT_TRUE(t.value("invariants_ok", false)) << "frame " << t["frame"];
    EXPECT_EQ(t.value("penetrations", -1), 0) << "frame " << t["frame"];
    o.max_stretch = std::max(o.max_stretch, t["max_stretch"].get<double>());
    o.elastic_energy = std::max(o.elastic_energy, t["elastic_energy"].get<double>());
    o.self_pairs = std::max(o.self_pairs, t.value("proximity_pairs_self", 0L));
  }
  return o;
}

}  // namespace

TEST(RunFineSheet, NeighbouringEdgesOfASheetFinerThanTheProximityDistanceDoNotRepel) {
  const Outcome with = run(0.5), without = run(0.0);
  EXPECT_LT(with.max_stretch, 1.1);
  EXPECT_LT(with.elastic_energy, 0.01);  // J
  EXPECT_GT(without.self_pairs, 20 * std::max(with.self_pairs, 1L)) << "in-plane pairs without the test";
  EXPECT_GT(without.max_stretch, 1.2) << "the stretch the in-plane pairs cause";
  EXPECT_GT(without.elastic_energy, 10 * with.elastic_energy);
}
