// Studies: key paths, variant expansion and validation, run summaries, resumable parallel runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "loom/core/errors.hpp"
#include "loom/experiments/study/key_path.hpp"
#include "loom/experiments/study/run_summary.hpp"
#include "loom/experiments/study/study.hpp"
#include "loom/experiments/study/study_plots.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::experiments;
namespace fs = std::filesystem;

TEST(KeyPath, SetGetAndWildcard) {
  core::json j = core::json::parse(R"({"cloths": [{"remesh": {}}, {"remesh": {"sizing": {"size_min": 1}}}]})");
  EXPECT_EQ(set_by_key_path(j, "cloths[1].remesh.sizing.size_min", 0.5), 1);
  EXPECT_EQ(j["cloths"][1]["remesh"]["sizing"]["size_min"], 0.5);
  EXPECT_EQ(set_by_key_path(j, "cloths[*].remesh.sizing.criteria.compression", false), 2);
  EXPECT_EQ(j["cloths"][0]["remesh"]["sizing"]["criteria"]["compression"], false);
  ASSERT_NE(get_by_key_path(j, "cloths[1].remesh.sizing.size_min"), nullptr);
  EXPECT_EQ(get_by_key_path(j, "cloths[7].remesh"), nullptr);
  EXPECT_THROW(set_by_key_path(j, "cloths[9].x", 1), ConfigError);
  EXPECT_THROW(set_by_key_path(j, "cloths[0].remesh.sizing.criteria.compression.x", 1), ConfigError);
  EXPECT_THROW(parse_key_path("a..b"), ConfigError);
  EXPECT_THROW(parse_key_path("a[x]"), ConfigError);
  EXPECT_THROW(parse_key_path("a[1"), ConfigError);
}

TEST(RunSummary, TotalsFromTelemetry) {
  std::vector<core::json> recs;
  for (int f = 0; f <= 4; ++f)
    recs.push_back({{"frame", f},
                    {"faces", 100 * (f + 1)},
                    {"vertices", 60 * (f + 1)},
                    {"wall_s", f == 0 ? 9.0 : 0.1 * f},
                    {"phases", {{"physics", 0.3}, {"remeshing", 0.1}}},
                    {"penetrations", f == 3 ? 2 : 0},
                    {"invariants_ok", f != 4},
                    {"improve_s", 0.01 * f},
                    {"relocation_world_max", f == 2 ? 0.004 : 0.001},
                    {"quality", {{"metric", {{"min_angle_deg", {{"p5", 30.0 + f}, {"min", 20.0 - f}}}}},
                                 {"material", {{"aspect", {{"min", f == 3 ? 0.15 : 0.3}}}}}}}});
  core::json s = summarize_telemetry(recs);
  EXPECT_EQ(s["frames"], 4);
  EXPECT_DOUBLE_EQ(s["faces_mean"].get<double>(), 300.0);
  EXPECT_DOUBLE_EQ(s["faces_max"].get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(s["vertices_mean"].get<double>(), 180.0);
  EXPECT_NEAR(s["s_per_frame_median"].get<double>(), 0.25, 1e-12);  // frames 1..4, frame 0 excluded
  EXPECT_NEAR(s["wall_s"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(s["phase_shares"]["remeshing"].get<double>(), 0.25, 1e-12);
  EXPECT_EQ(s["penetrations_total"].get<double>(), 2);
  EXPECT_FALSE(s["invariants_ok"].get<bool>());
  EXPECT_DOUBLE_EQ(s["metric_min_angle_p5_median"].get<double>(), 32.0);
  // The worst frame (frame 0 included: its quality is the first remesh's).
  EXPECT_DOUBLE_EQ(s["metric_min_angle_p5_worst"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(s["metric_min_angle_min_worst"].get<double>(), 16.0);
  EXPECT_DOUBLE_EQ(s["material_aspect_min_worst"].get<double>(), 0.15);
  // The quality passes: 0.01 + 0.02 + 0.03 + 0.04 s of the 1 s of frames 1..4.
  EXPECT_NEAR(s["improve_share"].get<double>(), 0.10, 1e-12);
  EXPECT_DOUBLE_EQ(s["relocation_world_max"].get<double>(), 0.004);
}

TEST(StaticRemeshStudy, CasesVariantsOutputsAndBadSettings) {
  StaticRemeshSpec spec;
  spec.ratios = {1, 5};
  spec.angles_deg = {0, 45};
  spec.variants = {{"improve", core::json::object()},
                   {"plain", {{"improve.smooth_sweeps", 0}, {"improve.swap_sweeps", 0}, {"improve.collapse_sweeps", 0}}}};
  const auto results = run_static_remesh_study(spec);
  ASSERT_EQ(results.size(), 8u);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto &a = results[i], &b = results[i + 4];
    EXPECT_EQ(a.variant, "improve");
    EXPECT_EQ(b.variant, "plain");
    EXPECT_LE(a.faces, b.faces) << "the quality passes add no faces";
    EXPECT_EQ(b.relocations, 0);
    EXPECT_LE(a.edge_max, 1.0);
    EXPECT_EQ(a.metric_angles.size(), static_cast<std::size_t>(a.faces));
    EXPECT_GE(a.metric_min, a.corner_bound - 1e-6 > 20 ? 20.0 : a.corner_bound - 1e-6);
  }
  EXPECT_NEAR(results[1].corner_bound, 90.0, 1e-9) << "1:1 at 45°: the square's corners stay right angles";
  EXPECT_NEAR(results[3].corner_bound, 2 * std::atan(0.2) * 180 / M_PI, 1e-9) << "5:1 at 45°";
  EXPECT_GT(results[3].metric_p5, results[7].metric_p5 + 2) << "5:1 at 45°, improve against plain";
  const std::string dir = test::temp_dir();
  const auto pngs = write_static_remesh_outputs(spec, results, dir);
  EXPECT_EQ(pngs.size(), 4u);
  const std::string csv = test::read_file(dir + "/static/summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9) << csv;
  EXPECT_NE(csv.find("improve,5,45,\"0.1,0.02,45\""), std::string::npos) << csv;
  EXPECT_NE(test::read_file(dir + "/static/summary.md").find("| plain | 5:1 | 45.0° |"), std::string::npos);
  // A setting the remesh parameters do not have names the variant and the key path.
  spec.variants = {{"typo", {{"improve.smooth_sweep", 2}}}};
  try {
    run_static_remesh_study(spec);
    FAIL() << "an unknown key path was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("static_remesh.variants.typo.set.improve.smooth_sweep"), std::string::npos) << e.what();
  }
  spec.variants = {{"bad", {{"improve.smooth_sweeps", -1}}}};
  EXPECT_THROW(run_static_remesh_study(spec), ConfigError);
}

TEST(StaticRemeshStudy, StudyFilesRefuseBadStaticParts) {
  const std::string dir = test::temp_dir();
  const auto refused = [&](const std::string& body, const std::string& message) {
    const std::string path = test::write_text(dir, "s.json", body);
    try {
      load_study(path);
      ADD_FAILURE() << "accepted: " << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  refused(R"({"static_remesh": {"ratios": [0.5], "angles_deg": [0]}})", "static_remesh.ratios");
  refused(R"({"static_remesh": {"ratios": [5], "angles_deg": []}})", "static_remesh.angles_deg");
  refused(R"({"static_remesh": {"ratios": [5], "angles_deg": ["x"]}})", "static_remesh.angles_deg[0]");
  refused(R"({"static_remesh": {"ratios": [5], "angles_deg": [0], "size": 0}})", "static_remesh.size");
  refused(R"({"static_remesh": {"ratio": [5]}})", "static_remesh.ratio");
  refused(R"({})", "scenes");
  // A study of only the static part is valid.
  const StudySpec ok = load_study(test::write_text(dir, "ok.json", R"({"static_remesh": {"ratios": [5], "angles_deg": [0]}})"));
  EXPECT_EQ(ok.static_remesh.ratios.size(), 1u);
  EXPECT_TRUE(ok.scenes.empty());
}

TEST(RunSummary, MalformedTelemetryNamesLine) {
  std::string dir = test::temp_dir();
  test::write_text(dir, "telemetry.jsonl", "{\"frame\": 0}\n{\"frame\": \n");
  try {
    read_telemetry(dir + "/telemetry.jsonl");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

namespace {
std::string write_scene(const std::string& dir) {
  return test::write_text(dir, "twist.json", R"({"cloths": [{"sheet": {"nx": 2, "ny": 2}}], "end_frame": 50})");
}
}  // namespace

TEST(Study, ExpansionAblatesCriteriaAndSweeps) {
  std::string dir = test::temp_dir();
  write_scene(dir);
  StudySpec spec;
  spec.scenes = {"twist.json"};
  spec.frames = 3;
  spec.ablate_criteria = true;
  spec.compare_combine = true;
  spec.uniform = true;
  spec.sweeps.push_back({"cloths[0].remesh.sizing.refine_angle", core::json::array({0.2, 0.4})});
  auto runs = expand_study(spec, dir);
  std::vector<std::string> ids;
  for (const auto& r : runs) ids.push_back(r.id);
  std::vector<std::string> expected = {"twist__baseline", "twist__uniform", "twist__no_curvature_dihedral",
                                       "twist__no_curvature_normals", "twist__no_compression", "twist__no_velocity",
                                       "twist__no_obstacle", "twist__combine_sum", "twist__refine_angle=0.2",
                                       "twist__refine_angle=0.4"};
  EXPECT_EQ(ids, expected);
  EXPECT_EQ(runs[0].scene["end_frame"], 3);
  EXPECT_TRUE(runs[1].uniform);
  EXPECT_EQ(runs[4].scene["cloths"][0]["remesh"]["sizing"]["criteria"]["compression"], false);
  EXPECT_EQ(runs[7].scene["cloths"][0]["remesh"]["sizing"]["combine"], "sum");
  EXPECT_EQ(runs[9].scene["cloths"][0]["remesh"]["sizing"]["refine_angle"], 0.4);
}

// A variant's scene lives in its run folder, so the files the scene names relative to its own
// folder (meshes and material data files) become absolute paths to the same files; absolute
// paths and generated sheets are left as they are.
TEST(Study, RelativeFilePathsOfTheSceneBecomeAbsolute) {
  const std::string dir = test::temp_dir();
  fs::create_directories(fs::path(dir) / "meshes");
  const std::string square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";
  test::write_text(dir + "/meshes", "cloth.obj", square);
  test::write_text(dir, "s.json", R"({"collision": {"enabled": false},
                                      "cloths": [{"mesh": "meshes/cloth.obj", "material": {"data": "mat/knit.json"}},
                                                 {"sheet": {"nx": 2, "ny": 2}, "material": {"data": "/abs/silk.json"}}],
                                      "obstacles": [{"mesh": "meshes/cloth.obj"}]})");
  StudySpec spec;
  spec.scenes = {"s.json"};
  const auto runs = expand_study(spec, dir);
  ASSERT_EQ(runs.size(), 1u);
  const auto& sc = runs[0].scene;
  const auto abs = [&](const std::string& rel) { return fs::absolute(fs::path(dir) / rel).lexically_normal().string(); };
  EXPECT_EQ(sc["cloths"][0]["mesh"], abs("meshes/cloth.obj"));
  EXPECT_EQ(sc["cloths"][0]["material"]["data"], abs("mat/knit.json"));
  EXPECT_EQ(sc["cloths"][1]["material"]["data"], "/abs/silk.json");
  EXPECT_FALSE(sc["cloths"][1].contains("mesh"));
  EXPECT_EQ(sc["obstacles"][0]["mesh"], abs("meshes/cloth.obj"));
}

// repeat: every variant runs N times as <variant>-rK with identical scenes; summary.md then has
// the medians over the repeats (here of 0.5, 1.5 and 0.7 s per frame: 0.7, min 0.5, max 1.5).
TEST(Study, RepeatsAndTheirMedians) {
  std::string dir = test::temp_dir();
  write_scene(dir);
  StudySpec spec;
  spec.scenes = {"twist.json"};
  spec.repeat = 3;
  auto runs = expand_study(spec, dir);
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].id, "twist__baseline-r1");
  EXPECT_EQ(runs[2].id, "twist__baseline-r3");
  EXPECT_EQ(runs[1].base_variant, "baseline");
  EXPECT_EQ(runs[0].scene, runs[2].scene);
  std::vector<StudyRunStatus> st;
  const double wall[3] = {0.5, 1.5, 0.7};
  for (int k = 0; k < 3; ++k) {
    const std::string run_dir = dir + "/study/runs/" + runs[k].id;
    fs::create_directories(run_dir);
    std::ofstream t(run_dir + "/telemetry.jsonl");
    for (int f = 0; f < 3; ++f)
      t << "{\"frame\": " << f << ", \"time\": " << f << ", \"faces\": 10, \"vertices\": 8, \"wall_s\": "
        << (f ? wall[k] : 0.0) << "}\n";
    t.close();
    st.push_back({runs[k], false, false, 0, ""});
  }
  write_study_summary(st, dir + "/study");
  std::ifstream md(dir + "/study/summary.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("## Medians over repeats"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("| baseline | twist | 3 | 8 | 0.7 | 0.5 | 1.5 |"), std::string::npos) << text.str();
  core::json j = {{"scenes", {"twist.json"}}, {"repeat", 0}};
  std::string f = test::write_text(dir, "bad_study.json", j.dump());
  try {
    load_study(f);
    ADD_FAILURE() << "repeat 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_study.json: repeat: "), std::string::npos) << e.what();
  }
}

TEST(Study, WrongKeyPathNamesTheVariant) {
  std::string dir = test::temp_dir();
  write_scene(dir);
  StudySpec spec;
  spec.scenes = {"twist.json"};
  spec.variants.push_back({"typo", {{"cloths[0].remesh.sizing.refine_angel", 0.2}}, false});
  try {
    expand_study(spec, dir);
    FAIL();
  } catch (const ConfigError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("variant typo of twist"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'refine_angle'?"), std::string::npos) << m;
  }
}

TEST(Study, StudyFileIsStrict) {
  std::string dir = test::temp_dir();
  std::string p = test::write_text(dir, "s.json", R"({"scenes": ["a.json"], "ablate_critera": true})");
  try {
    load_study(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'ablate_criteria'?"), std::string::npos) << e.what();
  }
}

TEST(Study, RunsInParallelAndResumes) {
  std::string dir = test::temp_dir();
  write_scene(dir);
  // A stand-in for `loom run`: writes three telemetry records and counts its invocations.
  std::string fake = test::write_text(dir, "fake_loom.sh",
                                      "#!/bin/sh\n"
                                      "out=\"$4\"\n"
                                      "echo x >> \"" + dir + "/invocations\"\n"
                                      "sleep 0.2\n"
                                      "for f in 0 1 2; do echo \"{\\\"frame\\\": $f, \\\"time\\\": $f, \\\"faces\\\": 10, \\\"vertices\\\": 8, "
                                      "\\\"wall_s\\\": 0.5, \\\"phases\\\": {\\\"remeshing\\\": 0.1, \\\"physics\\\": 0.4}}\" "
                                      ">> \"$out/telemetry.jsonl\"; done\n"
                                      "case \"$out\" in *no_velocity*) exit 3;; esac\n");
  chmod(fake.c_str(), 0755);
  StudySpec spec;
  spec.scenes = {"twist.json"};
  spec.ablate_criteria = true;
  auto runs = expand_study(spec, dir);
  StudyOptions opt;
  opt.out_dir = dir + "/study";
  opt.jobs = 2;
  opt.loom_exe = fake;
  opt.poll_interval_s = 0.02;
  int ticks = 0;
  opt.on_tick = [&] { ++ticks; };
  int calls = 0;
  auto st = run_study(runs, opt, [&](const StudyRunStatus&, int done, int total) {
    ++calls;
    EXPECT_LE(done, total);
  });
  EXPECT_EQ(calls, 6);
  EXPECT_GT(ticks, 0) << "progress is polled while runs are in flight";
  int failed = 0;
  for (const auto& s : st) failed += s.exit_code != 0;
  EXPECT_EQ(failed, 1);
  write_study_summary(st, opt.out_dir);
  std::ifstream csv(opt.out_dir + "/summary.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("variant,", 0), 0u) << header;
  int rows = 0;
  bool saw_share = false;
  while (std::getline(csv, line)) {
    ++rows;
    saw_share |= line.find(",0.2,") != std::string::npos;  // remeshing share 0.1 / 0.5
  }
  EXPECT_EQ(rows, 6);
  EXPECT_TRUE(saw_share);
  EXPECT_TRUE(fs::exists(opt.out_dir + "/summary.md"));

  // Plots: faces and time per frame for the scene, one series per variant; the fake runs wrote
  // no frames, so every quality histogram is reported missing with the run's name.
  const StudyPlotsResult plots = write_study_plots(st, opt.out_dir);
  EXPECT_TRUE(fs::exists(opt.out_dir + "/plots/twist_faces.png"));
  EXPECT_TRUE(fs::exists(opt.out_dir + "/plots/twist_time_per_frame.png"));
  EXPECT_TRUE(fs::exists(opt.out_dir + "/plots/time_vs_vertices.png"));
  EXPECT_EQ(plots.written.size(), 3u);
  ASSERT_EQ(plots.missing.size(), 6u);
  EXPECT_NE(plots.missing[0].find("twist__"), std::string::npos) << plots.missing[0];

  // Second invocation: the five finished runs are skipped, the failed one runs again.
  auto st2 = run_study(runs, opt, nullptr);
  int skipped = 0;
  for (const auto& s : st2) skipped += s.skipped;
  EXPECT_EQ(skipped, 5);
  std::ifstream inv(dir + "/invocations");
  int n = 0;
  while (std::getline(inv, line)) ++n;
  EXPECT_EQ(n, 7);
}

// Per-triangle minimum angles of a frame file: a right isosceles triangle in material space
// (45°) stretched to 2:1 in world space (atan(1/2) = 26.57°).
TEST(StudyPlots, FrameMinAngles) {
  std::string dir = test::temp_dir();
  std::string obj = test::write_text(dir, "f.obj", "v 0 0 0\nv 2 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  const FrameAngles a = frame_min_angles(obj);
  ASSERT_EQ(a.material.size(), 1u);
  ASSERT_EQ(a.world.size(), 1u);
  EXPECT_NEAR(a.material[0], 45.0, 1e-9);
  EXPECT_NEAR(a.world[0], std::atan(0.5) * 180 / M_PI, 1e-9);
  EXPECT_THROW(frame_min_angles(dir + "/missing.obj"), loom::Error);
}

// loom compare: two runs' summaries side by side with ratios, one row per phase share present.
TEST(Compare, TwoRunsSideBySide) {
  std::string dir = test::temp_dir();
  auto write_run = [&](const std::string& name, int vertices, double wall) {
    fs::create_directories(dir + "/" + name);
    std::ofstream t(dir + "/" + name + "/telemetry.jsonl");
    for (int f = 0; f < 3; ++f)
      t << "{\"frame\": " << f << ", \"time\": " << f << ", \"faces\": " << 2 * vertices << ", \"vertices\": " << vertices
        << ", \"wall_s\": " << (f ? wall : 0.0) << ", \"phases\": {\"remeshing\": " << (f ? 0.1 * wall : 0.0)
        << ", \"linear_solve\": " << (f ? 0.9 * wall : 0.0) << "}, \"penetrations\": 0}\n";
  };
  write_run("adaptive", 1000, 2.0);
  write_run("uniform", 8000, 16.0);
  const auto r = test::run_loom("compare " + dir + "/adaptive " + dir + "/uniform");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("vertices (mean)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.125"), std::string::npos) << "vertex and time ratios A/B\n" << r.out;
  EXPECT_NE(r.out.find("linear_solve share"), std::string::npos) << r.out;
  const auto bad = test::run_loom("compare " + dir + "/adaptive");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.out.find("usage: loom compare"), std::string::npos) << bad.out;
}
