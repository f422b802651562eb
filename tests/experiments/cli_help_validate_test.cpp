// The command line's per-command help, option errors, and `loom validate` running every check
// `loom run` makes before its first step (naming the scene file).
#include <gtest/gtest.h>

#include "test_support.hpp"

using loom::test::run_loom;
using loom::test::write_text;

namespace {
void expect_output(const loom::test::CommandResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.exit_code, code) << r.out;
  EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
}
}  // namespace

TEST(CliHelp, EveryCommandHasHelpThreeWays) {
  for (const char* c : {"check", "validate", "convert", "params", "sheet", "primitive", "run", "study", "compare",
                        "remesh", "quality", "fuzz", "render", "ccd"}) {
    const std::string usage = std::string("usage: loom ") + c;
    expect_output(run_loom(std::string("help ") + c), 0, usage);
    expect_output(run_loom(std::string(c) + " --help"), 0, usage);
    expect_output(run_loom(std::string(c) + " -h"), 0, "options:");
  }
  expect_output(run_loom("help run"), 0, "--out DIR");
  expect_output(run_loom("help nosuch"), 2, "unknown command 'nosuch'");
}

TEST(CliOptions, CheckRefusesABadUvScale) {
  const std::string dir = loom::test::temp_dir();
  const std::string mesh = write_text(dir, "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const char* bad : {"0", "-2", "nan", "inf"})
    expect_output(run_loom("check " + mesh + " --uv-scale " + bad), 2, "--uv-scale: expected a positive, finite scale");
  expect_output(run_loom("check " + mesh + " --uv-scale 2"), 0, "ok:");
}

TEST(ValidateCli, RunsTheChecksRunMakesBeforeItsFirstStep) {
  const std::string dir = loom::test::temp_dir();
  write_text(dir, "square.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
  write_text(dir, "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  write_text(dir, "cw.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 0 1\nvt 1 0\nf 1/1 2/2 3/3\n");
  write_text(dir, "open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\n");
  struct Case {
    const char* scene;
    const char* needle;
  } cases[] = {
      {R"({"cloths": [{"mesh": "square.obj"}], "handles": [{"vertices": [99]}]})",
       "handles[0].vertices[0]: vertex id 99 is out of range"},
      {R"({"cloths": [{"mesh": "square.obj"}], "handles": [{"region": {"min": [5, 5], "max": [6, 6]}}]})",
       "handles[0]: the handle selects no vertex"},
      {R"({"cloths": [{"mesh": "quad.obj"}]})", "quad.obj:5: face with 4 vertices"},
      {R"({"cloths": [{"mesh": "cw.obj"}]})", "inverted_material_triangle"},
      {R"({"cloths": [{"sheet": {}}], "obstacles": [{"mesh": "open.obj"}]})", "the obstacle is open: edge 1-2"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const std::string scene = write_text(dir, "scene" + std::to_string(i++) + ".json", c.scene);
    auto r = run_loom("validate " + scene);
    expect_output(r, 1, c.needle);
    expect_output(r, 1, scene + ": ");
  }
  expect_output(run_loom("validate " + write_text(dir, "good.json", R"({"cloths": [{"mesh": "square.obj"}], "handles": [{"vertices": [0]}]})")),
                0, "ok:");
}

TEST(ValidateCli, JsonProblemsNameFileLineAndKey) {
  const std::string dir = loom::test::temp_dir();
  expect_output(run_loom("validate " + write_text(dir, "dup.json", "{\"cloths\": [{\"sheet\": {}}],\n\"end_frame\": 1,\n\"end_frame\": 2}")), 1,
                "dup.json:3: duplicate key 'end_frame' (first at line 2, again at line 3)");
  expect_output(run_loom("validate " + write_text(dir, "big.json", "{\"cloths\": [{\"sheet\": {}}],\n\"gravity\": [0, 0, 1e999]}")), 1,
                "big.json:2: gravity[2]: the number 1e999 is out of range");
  expect_output(run_loom("validate " + write_text(dir, "g2.json", "{\"cloths\": [{\"sheet\": {}}], \"gravity\": [0, 0]}")), 1,
                "got an array of 2");
  expect_output(run_loom("validate " + write_text(dir, "ef.json", "{\"cloths\": [{\"sheet\": {}}], \"end_frame\": 9223372036854775808}")), 1,
                "out of range [0, 2147483647]");
}
