// loom remesh, loom quality, loom fuzz through the command line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using loom::test::run_loom;

namespace {

std::string make_sheet(const std::string& dir, int n) {
  std::string path = dir + "/sheet.obj";
  auto r = run_loom("sheet -o " + path + " --nx " + std::to_string(n) + " --ny " + std::to_string(n));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return path;
}

nlohmann::json parse_json(const std::string& text) {
  auto start = text.find('{');
  return nlohmann::json::parse(text.substr(start == std::string::npos ? 0 : start));
}

}  // namespace

TEST(RemeshCli, RemeshThenQualityMeetsTheSize) {
  std::string dir = loom::test::temp_dir();
  std::string in = make_sheet(dir, 2), out = dir + "/out.obj";
  auto r = run_loom("remesh " + in + " --size 0.1,0.02,30 -o " + out + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto stats = parse_json(r.out);
  EXPECT_GT(stats["splits"].get<long>(), 100);
  EXPECT_TRUE(stats["split_converged"].get<bool>());
  ASSERT_TRUE(std::filesystem::exists(out));
  EXPECT_EQ(run_loom("check " + out).exit_code, 0);
  auto q = run_loom("quality " + out + " --size 0.1,0.02,30 --json");
  ASSERT_EQ(q.exit_code, 0) << q.out;
  auto j = parse_json(q.out);
  EXPECT_LE(j["metric"]["edge_size"]["max"].get<double>(), 1.0);
  EXPECT_GE(j["metric"]["edge_size"]["share_in_half_one"].get<double>(), 0.8);
  EXPECT_GE(j["metric"]["min_angle_deg"]["p5"].get<double>(), 30.0);
  for (const char* space : {"material", "world", "metric"})
    for (const char* k : {"min", "p1", "p5", "p50"}) {
      EXPECT_TRUE(j[space]["min_angle_deg"].contains(k));
      EXPECT_TRUE(j[space]["aspect"].contains(k));
    }
  EXPECT_TRUE(j["metric"]["edge_size"].contains("share_le_1"));
  EXPECT_TRUE(j["metric"]["edge_size"].contains("share_in_sqrt2"));
  // The quality passes (on by default) move vertices and keep the output valid; --no-improve is
  // the plain remesher.
  auto relaxed = run_loom("remesh " + in + " --size 0.1,0.02,30 -o " + dir + "/relaxed.obj --json");
  ASSERT_EQ(relaxed.exit_code, 0) << relaxed.out;
  EXPECT_GT(parse_json(relaxed.out)["relocations"].get<long>(), 100);
  EXPECT_EQ(run_loom("check " + dir + "/relaxed.obj").exit_code, 0);
  // Without --size the mesh's own sizing field is the metric; without --json a summary.
  auto plain = run_loom("quality " + out);
  EXPECT_EQ(plain.exit_code, 0) << plain.out;
  EXPECT_NE(plain.out.find("triangles"), std::string::npos);
}

TEST(RemeshCli, BadInputsAreClearErrors) {
  std::string dir = loom::test::temp_dir();
  std::string in = make_sheet(dir, 2);
  auto r = run_loom("remesh " + in + " --size fine -o " + dir + "/o.obj");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("'fine' is not a number"), std::string::npos) << r.out;
  r = run_loom("remesh " + in + " --size 0.1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("usage: loom remesh"), std::string::npos) << r.out;
  r = run_loom("remesh " + dir + "/missing.obj --size 0.1 -o " + dir + "/o.obj");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("missing.obj"), std::string::npos) << r.out;
  r = run_loom("quality " + in + " --size 0.1,-1,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("positive"), std::string::npos) << r.out;
  r = run_loom("fuzz --mesh torus --ops 10");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown mesh 'torus'"), std::string::npos) << r.out;
  r = run_loom("fuzz --ops -3");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--ops must be non-negative"), std::string::npos) << r.out;
  r = run_loom("fuzz --ops many");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("expected an integer"), std::string::npos) << r.out;
}

TEST(RemeshCli, FuzzBadOptionsAreClearErrors) {
  std::string dir = loom::test::temp_dir();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"--ops -1", "--ops must be non-negative (got -1)"},
      {"--ops abc", "--ops: expected an integer, got 'abc'"},
      {"--ops 10 --seed -4", "--seed must be non-negative (got -4)"},
      {"--mesh torus --ops 10", "unknown mesh 'torus' (known: sheet, hole, holes, two-components, seamed, or an OBJ file)"},
      {"--mesh " + dir + "/missing.obj --ops 10", dir + "/missing.obj"},
      {"--faces 0 --ops 10", "--faces must be positive (got 0)"},
      {"--faces lots", "--faces: expected an integer, got 'lots'"},
      {"--check-every -1 --ops 10", "--check-every must be non-negative (got -1)"},
      {"--mesh " + make_sheet(dir, 2) + " --faces 500 --ops 10", "--faces applies to the named meshes only"},
      {"--ops 10 extra", "unexpected argument 'extra'"},
      {"--opps 10", "unknown option '--opps'"},
  };
  for (const auto& c : cases) {
    auto r = run_loom("fuzz " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.message), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_EQ(r.out.find("ok:"), std::string::npos) << c.args << "\n" << r.out;
  }
}

TEST(RemeshCli, FuzzCleanRunExitsZeroAndKeepsTopology) {
  std::uint64_t seed = loom::test::test_seed(9);
  std::cout << "seed " << seed << "\n";
  for (const char* mesh : {"sheet", "holes", "two-components", "seamed"}) {
    auto r = run_loom(std::string("fuzz --mesh ") + mesh + " --ops 2000 --json --seed " + std::to_string(seed));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    auto j = parse_json(r.out);
    EXPECT_TRUE(j["ok"].get<bool>());
    // Only the seamed tube has sewn edges to split (in pairs).
    if (std::string(mesh) == "seamed") {
      EXPECT_GT(j["seam_splits"].get<long>(), 0);
    } else {
      EXPECT_EQ(j["seam_splits"].get<long>(), 0) << mesh;
    }
    EXPECT_EQ(j["euler_characteristic"][0], j["euler_characteristic"][1]);
    EXPECT_EQ(j["boundary_loops"][0], j["boundary_loops"][1]);
    EXPECT_NEAR(j["material_area"][0].get<double>(), j["material_area"][1].get<double>(), 1e-12);
    EXPECT_GT(j["collapses"].get<long>(), 50) << mesh;
    EXPECT_GE(j["face_counts"]["initial"].get<long>(), 10000) << mesh;
    // Per kind: performed and refused, adding up to the attempts.
    long performed = 0, refused = 0;
    for (const char* kind : {"split", "flip", "collapse", "relocate"}) {
      performed += j["by_kind"][kind]["performed"].get<long>();
      refused += j["by_kind"][kind]["refused"].get<long>();
      long why = 0;
      for (const auto& [_, n] : j["by_kind"][kind]["refused_by"].items()) why += n.get<long>();
      EXPECT_EQ(why, j["by_kind"][kind]["refused"].get<long>()) << mesh << " " << kind;
    }
    EXPECT_EQ(performed, j["performed"].get<long>());
    EXPECT_EQ(refused, j["refused"].get<long>());
    EXPECT_EQ(performed + refused, 2000);
    EXPECT_GE(performed, 1000) << mesh;
    EXPECT_EQ(j["checks"]["local"].get<long>(), performed);
    EXPECT_EQ(j["checks"]["unchanged"].get<long>(), refused);
  }
  // The text summary names the counts per kind and what was checked.
  auto text = run_loom("fuzz --faces 500 --ops 300 --check-every 100");
  ASSERT_EQ(text.exit_code, 0) << text.out;
  for (const char* part : {"ok: mesh hole, seed 1, 300 operations attempted", "  split: ", "  flip: ", "  collapse: ", "  relocate: ",
                           "touched-star checks", "refused operations compared unchanged",
                           "whole-mesh invariant checks (every 100 operations and at the end)"})
    EXPECT_NE(text.out.find(part), std::string::npos) << part << "\n" << text.out;
  // A mesh file works too.
  std::string dir = loom::test::temp_dir();
  auto r = run_loom("fuzz --mesh " + make_sheet(dir, 4) + " --ops 500 --seed 2");
  EXPECT_EQ(r.exit_code, 0) << r.out;
}
