// ParaView output (`loom run --vtk`, `loom export --vtk`) read back with VTK's own reader:
// tests/experiments/vtk_read.py (Debian python3-vtk9) reports what vtkXMLPolyDataReader finds in
// every file each .pvd names; these tests check every field, the point, cell and time-step counts,
// --resume and --overwrite, and that the bytes are reproducible.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using loom::core::json;
using loom::test::run_loom;

namespace {

// VTK's reader on `vtk_dir`: the report, or nullopt with `why` saying why it could not run (no
// Python with VTK). A script failure is a test failure.
std::optional<json> read_back(const std::string& vtk_dir, std::string& why) {
  const std::string script = loom::test::source_dir() + "/tests/experiments/vtk_read.py";
  const std::string report = vtk_dir + "/../vtk_report.json";
  // Debian's python3-vtk9 is built for /usr/bin/python3; a python3 earlier on PATH may lack it.
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    const auto r = loom::test::run_command(std::string(python) + " " + script + " " + vtk_dir + " " + report);
    if (r.exit_code == 0) return loom::core::read_json_file(report);
    if (r.exit_code == 77 || r.exit_code == 127) {
      why += std::string(python) + ": " + r.out;
      continue;
    }
    ADD_FAILURE() << python << " " << script << " failed (" << r.exit_code << "): " << r.out;
    return std::nullopt;
  }
  why = "VTK's Python reader is not available (install Debian's python3-vtk9; ./run installs it): " + why;
  return std::nullopt;
}

#define READ_BACK_OR_SKIP(var, dir)                 \
  std::string why_##var;                            \
  const auto var##_opt = read_back(dir, why_##var); \
  if (!var##_opt && !why_##var.empty()) GTEST_SKIP() << why_##var; \
  ASSERT_TRUE(var##_opt.has_value());               \
  const json& var = *var##_opt

// box_sweep with the box moving linearly at (0, -1, 0) m/s: a remeshed cloth and a moving obstacle.
// `size_min` (m) given: that remesh.sizing.size_min (a --uniform run's mesh size).
std::string moving_box_scene(const std::string& dir, double size_min = 0) {
  const std::string scenes = loom::test::source_dir() + "/experiments/scenes";
  json s = loom::core::read_json_file(scenes + "/box_sweep.json");
  if (size_min > 0) s["cloths"][0]["remesh"]["sizing"]["size_min"] = size_min;
  s["obstacles"][0]["mesh"] = scenes + "/meshes/box.obj";
  s["obstacles"][0]["motion"] = {{"interpolation", "linear"},
                                 {"keyframes", json::array({{{"time", 0}, {"translate", {0, 0, 0}}},
                                                            {{"time", 10}, {"translate", {0, -10, 0}}}})}};
  return loom::test::write_text(dir, "scene.json", s.dump(2));
}

std::vector<json> telemetry(const std::string& run) {
  std::vector<json> out;
  std::ifstream in(run + "/telemetry.jsonl");
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

const std::vector<std::string> kFaceFields = {"material_size",  "material_anisotropy",    "stretch_max",
                                              "stretch_min",    "min_angle_material_deg", "min_angle_world_deg"};
const std::vector<std::string> kSizingFields = {"sizing_length_min", "sizing_length_max", "sizing_anisotropy"};

// Every file of the run's collections: the counts from telemetry.jsonl, every field present with
// the right number of components and tuples, times matching the telemetry.
void expect_run_files(const json& r, const std::string& run, const std::string& velocity, bool sizing) {
  const std::vector<json> tel = telemetry(run);
  ASSERT_EQ(r["collections"].size(), 2u) << r["collections"].dump();
  for (const char* object : {"cloth0", "obstacle0"}) {
    SCOPED_TRACE(object);
    const json& entries = r["collections"][object]["entries"];
    EXPECT_EQ(r["collections"][object]["type"], "Collection");
    ASSERT_EQ(entries.size(), tel.size()) << "one time step per frame";
    for (std::size_t i = 0; i < tel.size(); ++i) {
      const json& e = entries[i];
      EXPECT_EQ(e["time"].get<double>(), tel[i]["time"].get<double>());
      const json& f = r["files"][e["file"].get<std::string>()];
      SCOPED_TRACE(e["file"].get<std::string>());
      EXPECT_TRUE(f["errors"].empty()) << f["errors"].dump();
      EXPECT_EQ(f["time_value"].get<double>(), tel[i]["time"].get<double>());
      EXPECT_EQ(f["cells"], f["polys"]);
      EXPECT_EQ(f["cells"], f["triangles"]);
      const json& pd = f["point_data"];
      const json& cd = f["cell_data"];
      if (std::string(object) == "cloth0") {
        EXPECT_EQ(f["points"].get<int>(), tel[i]["vertices"].get<int>());
        EXPECT_EQ(f["cells"].get<int>(), tel[i]["faces"].get<int>());
        std::vector<std::string> fields = kFaceFields;
        if (sizing) fields.insert(fields.end(), kSizingFields.begin(), kSizingFields.end());
        EXPECT_EQ(cd.size(), fields.size()) << cd.dump();
        for (const std::string& name : fields) {
          ASSERT_TRUE(cd.contains(name)) << name;
          EXPECT_EQ(cd[name]["components"], 1) << name;
          EXPECT_EQ(cd[name]["tuples"], f["cells"]) << name;
          EXPECT_TRUE(cd[name]["all_finite"].get<bool>()) << name;
        }
        EXPECT_GE(cd["stretch_max"]["min"].get<double>(), cd["stretch_min"]["max"].get<double>() - 1.0);
        EXPECT_GE(cd["material_anisotropy"]["min"].get<double>(), 1.0 - 1e-12);
        EXPECT_LE(cd["min_angle_material_deg"]["max"].get<double>(), 60.0 + 1e-9);
        ASSERT_EQ(pd.size(), 2u) << pd.dump();
        ASSERT_TRUE(pd.contains(velocity)) << pd.dump();
        EXPECT_EQ(pd[velocity]["components"], 3);
        EXPECT_EQ(pd[velocity]["tuples"], f["points"]);
        EXPECT_TRUE(pd[velocity]["all_finite"].get<bool>());
        ASSERT_TRUE(pd.contains("material_coordinates"));
        EXPECT_EQ(pd["material_coordinates"]["components"], 2);
        EXPECT_EQ(pd["material_coordinates"]["tuples"], f["points"]);
        EXPECT_NEAR(pd["material_coordinates"]["max"].get<double>(), 1.0, 1e-12);  // the 1 m sheet
        if (i > 0) {
          EXPECT_LT(pd[velocity]["min"].get<double>(), -0.05) << "the cloth falls";
        }
      } else {
        EXPECT_EQ(f["points"], 8);
        EXPECT_EQ(f["cells"], 12);
        EXPECT_TRUE(cd.empty());
        ASSERT_TRUE(pd.contains("velocity_frame_average")) << pd.dump();
        const json& v = pd["velocity_frame_average"];
        EXPECT_EQ(v["components"], 3);
        EXPECT_EQ(v["tuples"], 8);
        EXPECT_NEAR(v["first"][1].get<double>(), -1.0, 1e-9) << "the box moves at 1 m/s along -y";
        EXPECT_NEAR(v["first"][0].get<double>(), 0.0, 1e-9);
      }
    }
  }
}

std::string vtk_file(const std::string& run, const std::string& name) { return loom::test::read_file(run + "/vtk/" + name); }

}  // namespace

TEST(RunVtk, OpensInVtksReaderWithEveryFieldAndTimeStep) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = moving_box_scene(dir), run = dir + "/run";
  const auto r = run_loom("run " + scene + " --out " + run + " --frames 3 --quiet --vtk");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  READ_BACK_OR_SKIP(report, run + "/vtk");
  expect_run_files(report, run, "velocity", /*sizing=*/true);
  // The cloth's points are the frame's OBJ vertices, in order.
  const auto obj = loom::test::obj_vertices(run + "/frames/00003.obj");
  const json& first = report["files"]["cloth0_00003.vtp"]["first_point"];
  for (int k = 0; k < 3; ++k) EXPECT_EQ(first[k].get<double>(), obj.at(0)(k));
}

TEST(RunVtk, UniformRunHasNoSizingFields) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = moving_box_scene(dir, 0.1), run = dir + "/run";
  const auto r = run_loom("run " + scene + " --out " + run + " --frames 1 --quiet --vtk --uniform");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  READ_BACK_OR_SKIP(report, run + "/vtk");
  expect_run_files(report, run, "velocity", /*sizing=*/false);
}

TEST(RunVtk, ResumeMatchesAFreshRunByteForByteAndOverwriteClears) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = moving_box_scene(dir), fresh = dir + "/fresh", resumed = dir + "/resumed";
  ASSERT_EQ(run_loom("run " + scene + " --out " + fresh + " --frames 4 --quiet --vtk").exit_code, 0);
  ASSERT_EQ(run_loom("run " + scene + " --out " + resumed + " --frames 2 --quiet --vtk").exit_code, 0);
  // A frame file from beyond the checkpoint (as a kill leaves them) must go, and the collection with it.
  loom::test::write_text(resumed + "/vtk", "cloth0_00007.vtp", "stale");
  const auto r = run_loom("run " + scene + " --out " + resumed + " --frames 4 --quiet --vtk --resume");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_FALSE(fs::exists(resumed + "/vtk/cloth0_00007.vtp"));
  for (const char* name : {"cloth0.pvd", "obstacle0.pvd", "cloth0_00000.vtp", "cloth0_00002.vtp", "cloth0_00004.vtp",
                           "obstacle0_00003.vtp"})
    EXPECT_EQ(vtk_file(resumed, name), vtk_file(fresh, name)) << name << " differs from the uninterrupted run's";
  EXPECT_FALSE(vtk_file(fresh, "cloth0_00004.vtp").empty());
  // Resuming at the last frame rewrites the collection without later frames.
  ASSERT_EQ(run_loom("run " + scene + " --out " + fresh + " --frames 4 --quiet --vtk --resume").exit_code, 0);
  EXPECT_EQ(vtk_file(resumed, "cloth0.pvd"), vtk_file(fresh, "cloth0.pvd"));
  // A kill after frame 3's files but before its checkpoint (the frame-2 checkpoint put back), resumed
  // without --vtk: frame 3's ParaView file goes and the collections list frames 0-2 only.
  const std::string partial = dir + "/partial";
  ASSERT_EQ(run_loom("run " + scene + " --out " + partial + " --frames 2 --quiet --vtk").exit_code, 0);
  fs::copy_file(partial + "/checkpoint.bin", dir + "/checkpoint_2.bin");
  ASSERT_EQ(run_loom("run " + scene + " --out " + partial + " --frames 3 --quiet --vtk --resume").exit_code, 0);
  ASSERT_TRUE(fs::exists(partial + "/vtk/cloth0_00003.vtp"));
  fs::copy_file(dir + "/checkpoint_2.bin", partial + "/checkpoint.bin", fs::copy_options::overwrite_existing);
  ASSERT_EQ(run_loom("run " + scene + " --out " + partial + " --frames 3 --quiet --resume").exit_code, 0);
  EXPECT_FALSE(fs::exists(partial + "/vtk/cloth0_00003.vtp"));
  const std::string pvd = vtk_file(partial, "obstacle0.pvd");
  EXPECT_NE(pvd.find("obstacle0_00002.vtp"), std::string::npos) << pvd;
  EXPECT_EQ(pvd.find("obstacle0_00003.vtp"), std::string::npos) << pvd;
  ASSERT_EQ(run_loom("run " + scene + " --out " + fresh + " --frames 1 --quiet --overwrite").exit_code, 0);
  EXPECT_FALSE(fs::exists(fresh + "/vtk")) << "--overwrite leaves the earlier run's ParaView files";
}

TEST(ExportVtk, WritesTheRunsFilesWithFrameAveragedVelocities) {
  const std::string dir = loom::test::temp_dir();
  const std::string scene = moving_box_scene(dir), run = dir + "/run";
  ASSERT_EQ(run_loom("run " + scene + " --out " + run + " --frames 3 --quiet --vtk").exit_code, 0);
  const auto e = run_loom("export " + run + " --vtk --out " + dir + "/exported");
  ASSERT_EQ(e.exit_code, 0) << e.out;
  EXPECT_NE(e.out.find("wrote 4 frames of 1 cloth and 1 obstacle"), std::string::npos) << e.out;
  READ_BACK_OR_SKIP(report, dir + "/exported");
  expect_run_files(report, run, "velocity_frame_average", /*sizing=*/false);
  READ_BACK_OR_SKIP(from_run, run + "/vtk");
  // The same geometry and face fields as the run's own files; obstacles identical.
  for (int f = 0; f <= 3; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "cloth0_%05d.vtp", f);
    const json& a = report["files"][name];
    const json& b = from_run["files"][name];
    EXPECT_EQ(a["first_point"], b["first_point"]) << name;
    for (const std::string& field : kFaceFields) {
      EXPECT_EQ(a["cell_data"][field]["min"], b["cell_data"][field]["min"]) << name << " " << field;
      EXPECT_EQ(a["cell_data"][field]["max"], b["cell_data"][field]["max"]) << name << " " << field;
    }
    std::snprintf(name, sizeof name, "obstacle0_%05d.vtp", f);
    EXPECT_EQ(loom::test::read_file(dir + "/exported/" + name), vtk_file(run, name)) << name;
  }
  // Exporting again into a folder holding ParaView files needs --overwrite; the output is reproducible.
  const std::string first = loom::test::read_file(dir + "/exported/cloth0_00002.vtp");
  const auto again = run_loom("export " + run + " --vtk --out " + dir + "/exported");
  EXPECT_EQ(again.exit_code, 2) << again.out;
  EXPECT_NE(again.out.find("--overwrite"), std::string::npos) << again.out;
  ASSERT_EQ(run_loom("export " + run + " --vtk --out " + dir + "/exported --overwrite").exit_code, 0);
  EXPECT_EQ(loom::test::read_file(dir + "/exported/cloth0_00002.vtp"), first);
}

TEST(ExportVtk, DefaultFolderAndHelp) {
  const std::string dir = loom::test::temp_dir();
  const std::string run = dir + "/run";
  ASSERT_EQ(run_loom("run " + loom::test::source_dir() + "/experiments/scenes/hanging_sheet.json --out " + run +
                     " --frames 2 --quiet").exit_code, 0);
  const auto e = run_loom("export " + run + " --vtk");
  ASSERT_EQ(e.exit_code, 0) << e.out;
  EXPECT_TRUE(fs::exists(run + "/vtk/cloth0.pvd"));
  EXPECT_TRUE(fs::exists(run + "/vtk/cloth0_00002.vtp"));
  READ_BACK_OR_SKIP(report, run + "/vtk");
  ASSERT_EQ(report["collections"]["cloth0"]["entries"].size(), 3u);
  const json& f = report["files"]["cloth0_00002.vtp"];
  EXPECT_EQ(f["points"], 441);
  EXPECT_EQ(f["cells"], 800);
  for (const char* args : {"help export", "export --help"}) {
    const auto h = run_loom(args);
    EXPECT_EQ(h.exit_code, 0);
    EXPECT_NE(h.out.find("usage: loom export RUN_DIR --vtk"), std::string::npos) << h.out;
    EXPECT_NE(h.out.find("velocity_frame_average"), std::string::npos) << h.out;
  }
  EXPECT_NE(run_loom("help run").out.find("--vtk"), std::string::npos);
}
