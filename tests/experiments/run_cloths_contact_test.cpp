// Contact between different cloths (issue 14), through `loom run`: a sheet thrown at 10 m/s onto
// another held by its corners travels 5 cm per step, five times the proximity distance, so only
// the impact zones over both cloths stop it. Every frame ends with no intersecting face pair
// (cloth-cloth between the two cloths included) and the invariants kept; the thrown sheet stays
// above the held one; without self collisions the contact between the cloths still holds; and
// the same scene twice gives the same frames bit for bit.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

using loom::core::json;

namespace {

std::string frame(const std::string& dir, int f, int cloth) {
  char name[48];
  if (cloth == 0) std::snprintf(name, sizeof name, "/frames/%05d.obj", f);
  else std::snprintf(name, sizeof name, "/frames/%05d_cloth%d.obj", f, cloth);
  return dir + name;
}

// Mean height of a cloth's vertices within r of the vertical axis (NaN when there are none).
double central_height(const std::vector<Eigen::Vector3d>& v, double r) {
  double sum = 0;
  int n = 0;
  for (const auto& p : v)
    if (std::hypot(p.x(), p.y()) < r) sum += p.z(), ++n;
  return n ? sum / n : NAN;
}

std::string throw_scene(bool self_collisions) {
  return std::string(R"({
    "cloths": [
      {"sheet": {"width": 0.4, "height": 0.4, "nx": 4, "ny": 4},
       "transform": {"translate": [-0.2, -0.2, 0.0]},
       "remesh": {"sizing": {"size_min": 0.03, "size_max": 0.1}}},
      {"sheet": {"width": 0.3, "height": 0.3, "nx": 2, "ny": 2},
       "transform": {"translate": [-0.15, -0.15, 0.08]},
       "velocity": [0, 0, -10],
       "remesh": {"sizing": {"size_min": 0.03, "size_max": 0.1}}}
    ],
    "handles": [{"cloth": 0, "vertices": [0, 4, 20, 24]}],
    "collision": {"self_collisions": )") +
         (self_collisions ? "true" : "false") + R"(},
    "frame_time": 0.02, "frame_steps": 4, "end_frame": 10
  })";
}

void expect_contact_held(const std::string& out, const std::string& what) {
  const auto tel = loom::test::read_telemetry(out);
  ASSERT_EQ(tel.size(), 11u) << what;
  long between_impacts = 0, between_pairs = 0;
  for (const auto& t : tel) {
    const int f = t["frame"].get<int>();
    EXPECT_TRUE(t.value("invariants_ok", false)) << what << ", frame " << f;
    EXPECT_EQ(t.value("penetrations", -1), 0) << what << ", frame " << f;
    EXPECT_EQ(t.value("penetrations_between_cloths", -1), 0) << what << ", frame " << f;
    between_impacts += t.value("impacts_between_cloths", 0L);
    between_pairs += t.value("proximity_pairs_between_cloths", 0L);
    const double held = central_height(loom::test::obj_vertices(frame(out, f, 0)), 0.1);
    const double thrown = central_height(loom::test::obj_vertices(frame(out, f, 1)), 0.1);
    EXPECT_GT(thrown, held) << what << ", frame " << f << ": the thrown sheet went through";
  }
  EXPECT_GT(between_impacts, 0) << what << ": the impact zones between the cloths did the work";
  EXPECT_GT(between_pairs, 0) << what << ": proximity between the cloths";
}

}  // namespace

TEST(RunClothsContact, ThrownSheetStopsOnAnotherCloth) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "throw.json", throw_scene(true));
  for (const char* out : {"/a", "/b"}) {
    const auto r = loom::test::run_loom("run " + scene + " --out " + dir + out + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  expect_contact_held(dir + "/a", "self collisions on");
  for (int f = 0; f <= 10; ++f)
    for (int c = 0; c < 2; ++c)
      EXPECT_EQ(loom::test::read_file(frame(dir + "/a", f, c)), loom::test::read_file(frame(dir + "/b", f, c))) << "frame " << f << ", cloth " << c;
}

TEST(RunClothsContact, ContactBetweenClothsHoldsWithoutSelfCollisions) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::write_text(dir, "throw.json", throw_scene(false));
  const auto r = loom::test::run_loom("run " + scene + " --out " + dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  expect_contact_held(dir + "/out", "self collisions off");
  for (const auto& t : loom::test::read_telemetry(dir + "/out")) {
    EXPECT_EQ(t.value("impacts_self", 0), t.value("impacts_between_cloths", 0)) << "only pairs between cloths";
    EXPECT_EQ(t.value("proximity_pairs_self", 0), 0);
  }
}
