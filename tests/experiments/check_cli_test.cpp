// `loom check`: exit 0 on valid meshes, 1 on each class of broken mesh, 2 on unreadable files,
// always naming the problem and where it is; --json for scripts.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

using loom::test::run_loom;
using loom::test::write_text;

namespace {
struct Case {
  const char* name;
  const char* obj;
  int exit_code;
  const char* needle;  // appears in the output
};
}  // namespace

TEST(CheckCli, ExitCodesAndMessages) {
  std::string dir = loom::test::temp_dir();
  const Case cases[] = {
      {"valid", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n", 0, "ok:"},
      {"malformed", "v 0 0 0\nv 1 0 x\n", 2, "malformed.obj:2: malformed number"},
      {"range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", 2, "range.obj:4: vertex index 9 out of range"},
      {"quad", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", 2, "quad.obj:5: face with 4 vertices"},
      // Two panels sewn along world edge 2-3 (shared v, one vt per panel corner).
      {"seamed",
       "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 3 0\nvt 4 0\n"
       "vt 4 1\nvt 3 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 2/5 5/6 6/7\nf 2/5 6/7 3/8\n",
       0, "\"sewn_edges\":1,\"world_nodes\":6"},
      // Two panels sewn along world edge 1-2, both walking it the same way (one is mirrored).
      {"seam_orientation",
       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.5 -1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 5 0\nvt 6 0\nvt 5.5 1\n"
       "f 1/1 2/2 3/3\nf 1/4 2/5 4/6\n",
       1, "1 violation\nseam_orientation at world edge between node 0"},
      // A second panel touching the first at one vertex only (no sewn edge).
      {"seam_point",
       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 5 0\nvt 4 0\nvt 5 -1\n"
       "f 1/1 2/2 3/3\nf 1/4 4/5 5/6\n",
       1, "seam_vertex"},
      {"nan", "v 0 0 nan\n", 2, "nan.obj:1: non-finite"},
      {"empty", "", 2, "empty.obj: empty mesh file"},
      {"fin",
       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0 -1\nvt 0.5 1\n"
       "f 1/1 2/2 3/3\nf 2/2 1/1 4/4\nf 1/1 2/2 5/5\n",
       1, "non_manifold_edge at edge 0-1"},
      {"bowtie", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n", 1,
       "non_manifold_vertex at vertex 0"},
      {"inverted", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 0 1\nvt 1 0\nf 1/1 2/2 3/3\n", 1,
       "inverted_material_triangle at face 0"},
      {"degenerate", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\nvt 2 2\nf 1/1 2/2 3/3\n", 1,
       "degenerate_material_triangle at face 0"},
  };
  for (const auto& c : cases) {
    std::string path = write_text(dir, std::string(c.name) + ".obj", c.obj);
    auto r = run_loom("check " + path);
    EXPECT_EQ(r.exit_code, c.exit_code) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.needle), std::string::npos) << c.name << ": " << r.out;
  }
  auto missing = run_loom("check " + dir + "/does-not-exist.obj");
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  EXPECT_NE(missing.out.find("cannot open file"), std::string::npos) << missing.out;
}

TEST(CheckCli, JsonReport) {
  std::string dir = loom::test::temp_dir();
  std::string bad = write_text(dir, "bowtie.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n");
  auto r = run_loom("check " + bad + " --json");
  EXPECT_EQ(r.exit_code, 1);
  auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["ok"].get<bool>());
  ASSERT_FALSE(j["violations"].empty());
  EXPECT_EQ(j["violations"][0]["kind"], "non_manifold_vertex");
  EXPECT_EQ(j["violations"][0]["where"], "vertex 0");

  std::string good = write_text(dir, "good.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  r = run_loom("check " + good + " --json");
  EXPECT_EQ(r.exit_code, 0);
  j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_TRUE(j["violations"].empty());
  EXPECT_EQ(j["stats"]["euler_characteristic"], 1);

  std::string unreadable = write_text(dir, "bad.obj", "v 1 2\n");
  r = run_loom("check " + unreadable + " --json");
  EXPECT_EQ(r.exit_code, 2);
  auto brace = r.out.find('{');
  ASSERT_NE(brace, std::string::npos);
  auto last = r.out.rfind('}');
  j = nlohmann::json::parse(r.out.substr(brace, last - brace + 1));
  EXPECT_EQ(j["violations"][0]["kind"], "unreadable");
}

TEST(Cli, UnknownCommandAndOption) {
  auto r = run_loom("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown command 'frobnicate'"), std::string::npos);
  r = run_loom("check x.obj --jsno");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("unknown option '--jsno'"), std::string::npos) << r.out;
}

TEST(Cli, ValidateRejectsMisspeltKey) {
  std::string dir = loom::test::temp_dir();
  std::string path = write_text(dir, "s.json", R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"refine_angel": 0.2}}}]})");
  auto r = run_loom("validate " + path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("cloths[0].remesh.sizing.refine_angel"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean 'refine_angle'?"), std::string::npos) << r.out;
}
