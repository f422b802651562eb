// `loom compare --distance` on two real runs (the free-fall sheet and the same sheet 0.1 m higher:
// the same motion, so the distance is 0.1 m at every frame), its errors, and the study's
// "distance" key: parsing, reference resolution, summary columns.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "loom/core/errors.hpp"
#include "loom/core/params_io.hpp"
#include "loom/experiments/study/study.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;
using loom::test::run_loom;

namespace {

json json_of(const std::string& out) {
  const auto start = out.find('{');
  return start == std::string::npos ? json() : json::parse(out.substr(start));
}

// Two runs of free_fall, B translated by `offset` m along z; frames 0..2.
struct TwoRuns {
  std::string dir, a, b;
};
TwoRuns make_runs(double offset) {
  TwoRuns r;
  r.dir = loom::test::temp_dir();
  json scene = loom::core::read_json_file(loom::test::source_dir() + "/experiments/scenes/free_fall.json");
  const std::string sa = loom::test::write_text(r.dir, "a.json", scene.dump());
  scene["cloths"][0]["transform"]["translate"][2] = scene["cloths"][0]["transform"]["translate"][2].get<double>() + offset;
  const std::string sb = loom::test::write_text(r.dir, "b.json", scene.dump());
  r.a = r.dir + "/a", r.b = r.dir + "/b";
  EXPECT_EQ(run_loom("run " + sa + " --out " + r.a + " --frames 2 --quiet").exit_code, 0);
  EXPECT_EQ(run_loom("run " + sb + " --out " + r.b + " --frames 2 --quiet").exit_code, 0);
  return r;
}

}  // namespace

TEST(CompareDistance, OffsetRunsGiveTheOffset) {
  const TwoRuns r = make_runs(0.1);
  const auto res = run_loom("compare " + r.a + " " + r.b + " --distance --json");
  ASSERT_EQ(res.exit_code, 0) << res.out;
  const json j = json_of(res.out);
  ASSERT_TRUE(j.contains("distance")) << res.out;
  ASSERT_TRUE(j.contains("frames")) << "the usual comparison is still there";
  const json& d = j["distance"];
  EXPECT_EQ(d["frames"], json::array({0, 1, 2}));
  EXPECT_EQ(d["cloths"], 1);
  ASSERT_EQ(d["per_frame"].size(), 3u);
  for (const auto& row : d["per_frame"]) {
    EXPECT_NEAR(row["hausdorff"].get<double>(), 0.1, 1e-9) << row.dump();
    EXPECT_NEAR(row["mean"].get<double>(), 0.1, 1e-9) << row.dump();
    EXPECT_GE(row["hausdorff_upper"].get<double>(), row["hausdorff"].get<double>());
    EXPECT_FALSE(row["capped"].get<bool>());
  }
  EXPECT_NEAR(d["hausdorff_max"].get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(d["mean_max"].get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(d["per_cloth"][0]["hausdorff_max"].get<double>(), 0.1, 1e-9);

  const auto listed = run_loom("compare " + r.a + " " + r.b + " --distance --frames 2,0 --json");
  ASSERT_EQ(listed.exit_code, 0) << listed.out;
  EXPECT_EQ(json_of(listed.out)["distance"]["frames"], json::array({0, 2}));

  const auto table = run_loom("compare " + r.a + " " + r.b + " --distance");
  ASSERT_EQ(table.exit_code, 0) << table.out;
  EXPECT_NE(table.out.find("cloth 0: hausdorff max 0.1 "), std::string::npos) << table.out;

  // Without --distance nothing changes.
  EXPECT_FALSE(json_of(run_loom("compare " + r.a + " " + r.b + " --json").out).contains("distance"));
}

TEST(CompareDistance, BadInputsAreClearErrors) {
  const TwoRuns r = make_runs(0.05);
  const auto missing = run_loom("compare " + r.a + " " + r.b + " --distance --frames 1,7");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.out.find("frame 7 is missing: no file " + r.a + "/frames/00007.obj"), std::string::npos) << missing.out;
  for (const char* bad : {"1,x", "", "1,,2", "-3", "2,"}) {
    const auto res = run_loom("compare " + r.a + " " + r.b + " --distance --frames '" + bad + "'");
    EXPECT_EQ(res.exit_code, 2) << bad;
    EXPECT_NE(res.out.find("--frames"), std::string::npos) << bad << ": " << res.out;
  }
  // A second cloth in one run only.
  fs::copy_file(r.b + "/frames/00001.obj", r.b + "/frames/00001_cloth1.obj");
  const auto cloths = run_loom("compare " + r.a + " " + r.b + " --distance");
  EXPECT_EQ(cloths.exit_code, 2);
  EXPECT_NE(cloths.out.find("frame 1: '" + r.a + "' has 1 cloth(s), '" + r.b + "' has 2"), std::string::npos) << cloths.out;
  // A frame file that is not a mesh names the file.
  std::ofstream(r.a + "/frames/00002.obj") << "v 0 0 0\nf 1 2 3\n";
  const auto broken = run_loom("compare " + r.a + " " + r.b + " --distance --frames 2");
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_NE(broken.out.find(r.a + "/frames/00002.obj"), std::string::npos) << broken.out;
}

TEST(StudyDistance, ParsedAndStrict) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::source_dir() + "/experiments/scenes/free_fall.json";
  auto study = [&](const std::string& distance) {
    return loom::test::write_text(dir, "s.json", R"({"scenes": [")" + scene + R"("], "uniform": true, "repeat": 2,
      "sweeps": [{"key": "cloths[0].material.density", "values": [0.1, 0.2]}], "distance": )" + distance + "}");
  };
  using loom::experiments::load_study;
  const auto spec = load_study(study(R"({"reference": "uniform", "frames": [25, 50, 100]})"));
  EXPECT_EQ(spec.distance.reference, "uniform");
  EXPECT_EQ(spec.distance.frames, (std::vector<int>{25, 50, 100}));
  const auto runs = loom::experiments::expand_study(spec, dir);
  int with_reference = 0;
  for (const auto& r : runs) {
    if (r.base_variant == "uniform") {
      EXPECT_TRUE(r.distance_reference.empty()) << r.id;
      continue;
    }
    ++with_reference;
    // The reference of the same repeat.
    EXPECT_EQ(r.distance_reference, "free_fall__uniform" + r.variant.substr(r.base_variant.size())) << r.id;
    EXPECT_EQ(r.distance_frames, spec.distance.frames);
  }
  EXPECT_EQ(with_reference, 6);  // baseline and two sweep values, two repeats each

  auto error = [&](const std::string& distance, bool expand = false) {
    try {
      const auto s = load_study(study(distance));
      if (expand) loom::experiments::expand_study(s, dir);
    } catch (const loom::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(R"({"refrence": "uniform"})").find("distance.refrence: unknown key; did you mean 'reference'?"),
            std::string::npos) << error(R"({"refrence": "uniform"})");
  EXPECT_NE(error(R"({"reference": "uniform", "frames": [1, "x"]})").find("distance.frames[1]: expected an integer"),
            std::string::npos);
  EXPECT_NE(error(R"({"reference": "uniform", "frames": [-1]})").find("distance.frames: frames must be non-negative"),
            std::string::npos);
  EXPECT_NE(error(R"({"frames": [3]})").find("distance.reference: distance frames need a reference variant"),
            std::string::npos);
  EXPECT_NE(error(R"("uniform")").find("distance"), std::string::npos) << error(R"("uniform")");
  EXPECT_NE(error(R"({"reference": "fine"})", true).find("distance.reference: no variant named 'fine' for scene free_fall"),
            std::string::npos) << error(R"({"reference": "fine"})", true);
}

TEST(StudyDistance, SummaryColumnsAndPlot) {
  // Two variants of the free-fall sheet 0.1 m apart, compared at frame 1 and at frame 40 (past
  // the end: the last frame, 2).
  const std::string dir = loom::test::temp_dir();
  const std::string scene = loom::test::source_dir() + "/experiments/scenes/free_fall.json";
  const std::string path = loom::test::write_text(dir, "s.json", R"({"scenes": [")" + scene + R"("], "frames": 2,
    "variants": [{"name": "up", "set": {"cloths[0].transform.translate": [-0.5, -0.5, 2.1]}}],
    "distance": {"reference": "baseline", "frames": [1, 40]}})");
  const auto res = run_loom("study " + path + " --out " + dir + "/out");
  ASSERT_EQ(res.exit_code, 0) << res.out;
  std::ifstream csv(dir + "/out/summary.csv");
  std::string header, base, up;
  std::getline(csv, header), std::getline(csv, base), std::getline(csv, up);
  EXPECT_NE(header.find(",speedup,hausdorff_max,mean_distance_max,hausdorff_f1,hausdorff_f40"), std::string::npos) << header;
  auto ends_with = [](const std::string& s, const std::string& end) {
    return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
  };
  EXPECT_TRUE(ends_with(base, ",,,,,")) << base;  // the reference itself
  EXPECT_TRUE(ends_with(up, ",0.1,0.1,0.1,0.1")) << up;
  EXPECT_FALSE(ends_with(up, ",,0.1,0.1,0.1,0.1")) << "a speed-up against the reference: " << up;
  const json d = loom::core::read_json_file(dir + "/out/runs/free_fall__up/distance.json");
  EXPECT_EQ(d["reference"], "free_fall__baseline");
  EXPECT_EQ(d["frames"], json::array({1, 2}));
  EXPECT_TRUE(fs::exists(dir + "/out/plots/free_fall_distance_vs_time.png"));
}

TEST(StudyDistance, TableClampsFramesAndNamesRunsItCannotCompare) {
  // Hand-made run folders: ref and near (0.2 m above ref) with frames 0 and 1, and a failed run.
  const std::string out = loom::test::temp_dir();
  auto write_run = [&](const std::string& id, double z, double s_per_frame) {
    fs::create_directories(out + "/runs/" + id + "/frames");
    std::ofstream(out + "/runs/" + id + "/summary.json") << R"({"s_per_frame_median": )" << s_per_frame << "}\n";
    for (int f = 0; f < 2; ++f) {
      std::ofstream o(out + "/runs/" + id + "/frames/0000" + std::to_string(f) + ".obj");
      o << "v 0 0 " << z << "\nv 1 0 " << z << "\nv 1 1 " << z << "\nv 0 1 " << z << "\nf 1 2 3\nf 1 3 4\n";
    }
  };
  write_run("s__ref", 0.0, 2.0);
  write_run("s__near", 0.2, 0.5);
  std::vector<loom::experiments::StudyRunStatus> st(3);
  const char* ids[] = {"s__ref", "s__near", "s__broken"};
  for (int i = 0; i < 3; ++i) {
    st[i].run.id = ids[i];
    st[i].run.scene_file = "s.json";
    if (i > 0) st[i].run.distance_reference = "s__ref", st[i].run.distance_frames = {7, 0};
  }
  st[2].exit_code = 1;
  const auto t = loom::experiments::study_distance_table(st, out);
  ASSERT_EQ(t.headers, (std::vector<std::string>{"speedup", "hausdorff_max", "mean_distance_max", "hausdorff_f0",
                                                 "hausdorff_f7"}));
  ASSERT_EQ(t.cells.size(), 3u);
  EXPECT_EQ(t.cells[0], std::vector<std::string>(5));  // the reference
  EXPECT_EQ(t.cells[1], (std::vector<std::string>{"4", "0.2", "0.2", "0.2", "0.2"}));  // 2 s / 0.5 s per frame
  EXPECT_EQ(t.cells[2], std::vector<std::string>(5));
  ASSERT_EQ(t.notes.size(), 1u);
  EXPECT_EQ(t.notes[0], "s__broken: the run did not finish");
  const json d = loom::core::read_json_file(out + "/runs/s__near/distance.json");
  EXPECT_EQ(d["frames"], json::array({0, 1}));  // 7 is past the end: the last frame, 1
  EXPECT_EQ(d["requested_frames"], json::array({0, 7}));
  // Without references there are no columns.
  for (auto& s : st) s.run.distance_reference.clear();
  EXPECT_TRUE(loom::experiments::study_distance_table(st, out).headers.empty());
}
