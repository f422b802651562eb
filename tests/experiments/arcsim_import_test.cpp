// ARCSim scene files (experiments/arcsim.hpp): detection, the mapping of every key group onto
// Loom's scene, the motion spline of ARCSIM_FORMAT.md §3.2 against hand-computed values, motion
// files, obstacle patterns, and the clear refusal of everything unsupported or malformed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/experiments/arcsim.hpp"
#include "loom/experiments/sim/motion.hpp"
#include "test_support.hpp"

using namespace loom::experiments;
using loom::core::json;
namespace fs = std::filesystem;

namespace {
std::string examples() { return loom::test::source_dir() + "/experiments/arcsim"; }

// A folder laid out like the ARCSim root: conf/, meshes/ (square, sphere), materials/.
std::string arcsim_root() {
  const std::string dir = loom::test::temp_dir();
  fs::create_directories(dir + "/conf");
  fs::copy(examples() + "/meshes", dir + "/meshes", fs::copy_options::recursive);
  fs::copy(examples() + "/materials", dir + "/materials", fs::copy_options::recursive);
  return dir;
}

// A minimal valid scene body with `extra` members spliced in at the top level.
std::string scene_text(const std::string& extra, const std::string& cloth_extra = "") {
  return "// test scene\n{\"frame_time\": 0.04, \"frame_steps\": 2, \"end_time\": 0.4,\n"
         " \"cloths\": [{\"mesh\": \"meshes/square.obj\", \"materials\": [{\"data\": \"materials/knit.json\"}],\n"
         "   \"remeshing\": {\"refine_compression\": 0.01, \"size\": [0.05, 0.3], \"aspect_min\": 0.2}" +
         cloth_extra + "}]" + (extra.empty() ? "" : ",\n" + extra) + "}\n";
}

// The minimal scene with one piece of its text removed (a repeated key would be refused).
std::string without(const std::string& piece) {
  std::string t = scene_text("");
  return t.erase(t.find(piece), piece.size());
}

ArcsimImport import_text(const std::string& root, const std::string& text, bool ignore = false) {
  const std::string path = loom::test::write_text(root + "/conf", "scene.json", text);
  ArcsimImportOptions opt;
  opt.ignore_unsupported = ignore;
  opt.working_dir = root + "/nowhere";  // names resolve against the scene's folder or its parent
  return import_arcsim_scene(path, opt);
}

// `text` with the first `what` replaced by `with`.
std::string replaced(std::string text, const std::string& what, const std::string& with) {
  return text.replace(text.find(what), what.size(), with);
}

// The message of the ConfigError/ParseError that importing `text` throws ("" if none).
std::string error_of(const std::string& root, const std::string& text) {
  try {
    import_text(root, text);
  } catch (const loom::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ArcsimImport, RecognisesArcsimScenesByTheirKeys) {
  EXPECT_TRUE(looks_like_arcsim(json::parse(R"({"cloths": [{"mesh": "a.obj", "materials": []}]})")));
  EXPECT_TRUE(looks_like_arcsim(json::parse(R"({"cloths": [], "magic": {}})")));
  EXPECT_TRUE(looks_like_arcsim(json::parse(R"({"cloths": [], "obstacles": "body%04d.obj"})")));
  EXPECT_TRUE(looks_like_arcsim(json::parse(R"({"cloths": [], "handles": [{"nodes": [1]}]})")));
  EXPECT_FALSE(looks_like_arcsim(json::parse(R"({"cloths": [{"sheet": {}, "material": {}}]})")));
  EXPECT_FALSE(looks_like_arcsim(json::parse(R"({"cloths": [], "end_time": 2, "collision": {}})")));
}

TEST(ArcsimImport, SphereSweepMapsEveryKey) {
  ArcsimImportOptions opt;
  opt.working_dir = "/nonexistent";
  const ArcsimImport imp = import_arcsim_scene(examples() + "/conf/sphere_sweep.json", opt);
  const Scene& s = imp.scene;
  ASSERT_EQ(imp.warnings.size(), 1u);  // collision_stiffness is reported, not applied
  EXPECT_NE(imp.warnings[0].find("magic.collision_stiffness: not applied"), std::string::npos) << imp.warnings[0];
  EXPECT_DOUBLE_EQ(s.frame_time, 0.04);
  EXPECT_EQ(s.frame_steps, 8);
  EXPECT_EQ(s.end_frame, 125);  // end_time 5 s
  ASSERT_EQ(s.cloths.size(), 1u);
  const ClothSpec& c = s.cloths[0];
  EXPECT_EQ(fs::path(c.mesh), fs::path(examples() + "/meshes/square.obj").lexically_normal());
  EXPECT_EQ(c.obj_dialect, ObjDialect::Arcsim);
  EXPECT_TRUE(c.preserve_boundary);
  EXPECT_EQ(c.transform.translate, Eigen::Vector3d(-0.5, -1, 0.5));
  EXPECT_EQ(fs::path(c.material.data).filename(), "knit.json");
  EXPECT_DOUBLE_EQ(c.material.thicken, 2.0);
  EXPECT_TRUE(c.remesh.enabled);
  EXPECT_DOUBLE_EQ(c.remesh.sizing.size_min, 10e-3);
  EXPECT_DOUBLE_EQ(c.remesh.sizing.size_max, 200e-3);
  EXPECT_DOUBLE_EQ(c.remesh.sizing.refine_velocity, 0.5);
  ASSERT_EQ(s.handles.size(), 1u);
  EXPECT_EQ(s.handles[0].vertices, (std::vector<int>{2, 3}));
  EXPECT_TRUE(s.handles[0].soft);
  EXPECT_TRUE(s.handles[0].motion_relative);
  EXPECT_DOUBLE_EQ(s.handles[0].end_time, 7.0);
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].motion.interpolation, Interpolation::CatmullRom);
  EXPECT_EQ(s.obstacles[0].motion.keyframes.size(), 7u);
  EXPECT_DOUBLE_EQ(s.obstacles[0].motion.keyframes[2].scale, 0.1);
  EXPECT_EQ(s.gravity, Eigen::Vector3d(0, 0, -9.8));
  EXPECT_DOUBLE_EQ(s.collision.repulsion_thickness, 5e-3);
  EXPECT_DOUBLE_EQ(s.collision.projection_thickness, 5e-4);  // 0.1 x repulsion_thickness
  EXPECT_DOUBLE_EQ(s.collision.repulsion_stiffness, 1e3);  // Loom's own
  // Applied on request: collision_stiffness (N/m^3) x the finest vertex area sqrt(3)/2 size_min^2 / 2.
  opt.apply_collision_stiffness = true;
  EXPECT_NEAR(import_arcsim_scene(examples() + "/conf/sphere_sweep.json", opt).scene.collision.repulsion_stiffness,
              1e6 * std::sqrt(3.0) / 2 * 1e-4 / 2, 1e-9);
  EXPECT_DOUBLE_EQ(s.integrator.handle_stiffness, 1e3);
  EXPECT_DOUBLE_EQ(s.collision.friction_obstacle, 0.3);
  EXPECT_DOUBLE_EQ(s.collision.friction_cloth, 0.6);
  EXPECT_DOUBLE_EQ(s.wind.density, 1.0);
  EXPECT_EQ(imp.notes()["format"], "arcsim");
}

TEST(ArcsimImport, CatmullRomSplineMatchesHandComputedValues) {
  Motion m;
  m.interpolation = Interpolation::CatmullRom;
  for (auto [t, x] : {std::pair{0.0, 0.0}, {1.0, 1.0}, {2.0, 4.0}}) {
    Keyframe k;
    k.time = t;
    k.translate = Eigen::Vector3d(x, 0, 0);
    k.scale = 1 + x;  // the scale channel follows the same spline
    m.keyframes.push_back(k);
  }
  // Tangents: 0 at the ends, (4 - 0)/(2 - 0) = 2 in the middle. Hermite at s = 1/2:
  // x = (x0 + x1)/2 + d (m0 - m1)/8.
  EXPECT_NEAR(motion_pose(m, 0.5).translate.x(), 0.5 - 2.0 / 8, 1e-15);
  EXPECT_NEAR(motion_pose(m, 1.5).translate.x(), 2.5 + 2.0 / 8, 1e-15);
  EXPECT_NEAR(motion_pose(m, 0.5).scale, 1.5 - 2.0 / 8, 1e-15);
  EXPECT_EQ(motion_pose(m, 1.0).translate.x(), 1.0);   // at a key: the key
  EXPECT_EQ(motion_pose(m, -3.0).translate.x(), 0.0);  // before the first: held
  EXPECT_EQ(motion_pose(m, 9.0).translate.x(), 4.0);   // after the last: held
  // An explicit velocity replaces the computed tangent: at key 1, ẋ = 0.2.
  m.keyframes[1].velocity_given = true;
  m.keyframes[1].velocity.translate = Eigen::Vector3d(0.2, 0, 0);
  EXPECT_NEAR(motion_pose(m, 0.5).translate.x(), 0.5 - 0.2 / 8, 1e-15);
  // Rotation: the quaternion channels, normalised: halfway from 0° to 90° (zero end tangents)
  // is 45° by symmetry.
  Motion r;
  r.interpolation = Interpolation::CatmullRom;
  Keyframe a, b;
  b.time = 1;
  b.rotate_deg = 90;
  r.keyframes = {a, b};
  const Eigen::Vector3d p = motion_pose(r, 0.5).apply(Eigen::Vector3d::UnitX());
  EXPECT_NEAR(p.x(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(p.y(), std::sqrt(0.5), 1e-12);
}

TEST(ArcsimImport, PoseInverseUndoesThePose) {
  Pose p;
  p.translate = Eigen::Vector3d(1, 2, 3);
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  p.scale = 0.25;
  const Eigen::Vector3d x(0.3, -0.2, 0.9);
  EXPECT_LT((p.apply_inverse(p.apply(x)) - x).norm(), 1e-14);
  p.scale = 0;
  EXPECT_THROW(p.apply_inverse(x), loom::Error);
}

TEST(ArcsimImport, TimingForms) {
  const std::string root = arcsim_root();
  // Form B: timestep and save_frames; duration becomes the end.
  const std::string t = replaced(scene_text(""), "\"frame_time\": 0.04, \"frame_steps\": 2, \"end_time\": 0.4",
                                 "\"timestep\": 0.01, \"save_frames\": 4, \"duration\": 1.0");
  Scene s = import_text(root, t).scene;
  EXPECT_DOUBLE_EQ(s.frame_time, 0.04);
  EXPECT_EQ(s.frame_steps, 4);
  EXPECT_EQ(s.end_frame, 25);
  // duration with frame_time: taken as end_time, with a warning that ARCSim ignores it.
  const std::string d = replaced(scene_text(""), "\"end_time\": 0.4", "\"duration\": 0.2");
  const ArcsimImport imp = import_text(root, d);
  EXPECT_EQ(imp.scene.end_frame, 5);
  ASSERT_EQ(imp.warnings.size(), 1u);
  EXPECT_NE(imp.warnings[0].find("ignores 'duration'"), std::string::npos) << imp.warnings[0];
  // No end at all: refused (ARCSim runs until stopped).
  const std::string e = replaced(scene_text(""), ", \"end_time\": 0.4", "");
  EXPECT_NE(error_of(root, e).find("no end_time, end_frame or duration"), std::string::npos);
}

TEST(ArcsimImport, UnsupportedFeaturesAreRefusedByName) {
  const std::string root = arcsim_root();
  const std::string p = replaced(scene_text(""), "\"data\": \"materials/knit.json\"",
                                 "\"data\": \"materials/knit.json\", \"yield_curv\": 50");
  EXPECT_NE(error_of(root, p).find("cloths[0].materials[0].yield_curv: plasticity (`yield_curv`) is not supported yet"),
            std::string::npos)
      << error_of(root, p);
  const std::string circle = scene_text(R"("handles": [{"type": "circle", "label": 1}])");
  EXPECT_NE(error_of(root, circle).find("handles[0].type: circle handles"), std::string::npos) << error_of(root, circle);
  const std::string morph = scene_text(R"("morphs": [{"cloth": 0}])");
  EXPECT_NE(error_of(root, morph).find("morphs: morph targets"), std::string::npos);
  const std::string physics = scene_text(R"("disable": ["physics"])");
  EXPECT_NE(error_of(root, physics).find("disabling the dynamics"), std::string::npos);
  // --ignore-unsupported runs without them and lists them.
  const ArcsimImport imp = import_text(root, circle, /*ignore=*/true);
  ASSERT_EQ(imp.ignored.size(), 1u);
  EXPECT_NE(imp.ignored[0].find("circle handles"), std::string::npos);
  EXPECT_TRUE(imp.scene.handles.empty());
}

TEST(ArcsimImport, MalformedInputGivesItsKeyPath) {
  const std::string root = arcsim_root();
  struct Case {
    std::string text, expect;
  };
  const std::string steps = replaced(scene_text(""), "\"frame_steps\": 2", "\"frame_steps\": 2.0");
  const std::string missing = replaced(scene_text(""), "meshes/square.obj", "meshes/nothing.obj");
  const Case cases[] = {
      {steps, "frame_steps: expected an integer literal"},
      {missing, "cloths[0].mesh: file not found: 'meshes/nothing.obj' (tried "},
      {scene_text(R"("gravity": [0, -9.8])"), "gravity: expected a list of exactly 3 numbers, got 2 elements"},
      {scene_text(R"("motions": [[{"time": 1}, {"time": 1}]])"), "motions[0][1].time: keyframe times must increase strictly"},
      {scene_text(R"("motions": [[{"time": 0, "transform": {"rotate": [30, 0, 0, 0]}}]])"),
       "motions[0][0].transform.rotate: a zero rotation axis with a non-zero angle"},
      {scene_text(R"("handles": [{"nodes": [0], "motion": 3}])"), "handles[0].motion: motion 3 does not exist"},
      {scene_text(R"("handles": [{"nodes": [0], "type": "attach"}])"), "handles[0].type: unknown handle type 'attach'"},
      {scene_text(R"("handles": [{"nodes": [0], "cloth": 2}])"), "handles[0].cloth: cloth 2 does not exist"},
      {scene_text(R"("obstacles": [{"mesh": "meshes/sphere.obj", "start_time": 1}])"),
       "obstacles[0].start_time: obstacles that appear during the run"},
      {without("\"refine_compression\": 0.01, "), "refine_compression: missing"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(root, c.text);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "expected '" << c.expect << "', got '" << msg << "'";
    EXPECT_NE(msg.find("scene.json"), std::string::npos) << msg;  // the file is named
  }
  // A trailing comma is a syntax error with its line.
  try {
    import_text(root, "{\"frame_time\": 0.04,\n \"cloths\": [],\n}");
    FAIL() << "no error";
  } catch (const loom::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.json:3"), std::string::npos) << e.what();
  }
}

TEST(ArcsimImport, WarnsAboutWhatArcsimIgnores) {
  const std::string root = arcsim_root();
  const ArcsimImport imp = import_text(
      root, scene_text(R"("disable": "remeshing", "magic": {"friction": 0.2, "collision_stiffnes": 5}, "handles": [{"vertices": [0]}])"));
  std::string all;
  for (const auto& w : imp.warnings) all += w + "\n";
  EXPECT_NE(all.find("disable: a bare string is ignored"), std::string::npos) << all;
  EXPECT_NE(all.find("magic.friction: ignored"), std::string::npos) << all;
  EXPECT_NE(all.find("magic.collision_stiffnes: unknown ARCSim key, ignored as ARCSim ignores it (did you mean "
                     "'collision_stiffness'?)"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("handles[0].vertices: ARCSim 0.2.1 reads 'nodes'"), std::string::npos) << all;
  EXPECT_TRUE(imp.scene.handles.empty());
  EXPECT_TRUE(imp.scene.cloths[0].remesh.enabled);  // the bare string disabled nothing
}

TEST(ArcsimImport, DisableMapsModules) {
  const std::string root = arcsim_root();
  const Scene s = import_text(root, scene_text(R"("disable": ["remeshing", "proximity", "collision", "popfilter"])")).scene;
  EXPECT_FALSE(s.cloths[0].remesh.enabled);
  EXPECT_FALSE(s.collision.enabled);
}

TEST(ArcsimImport, MotionFilesAndObstaclePatterns) {
  const std::string root = arcsim_root();
  // Two bodies, three frames; body 1's second quaternion has the opposite sign (cleaned up).
  loom::test::write_text(root + "/meshes", "two.mot",
                         "NumFrames: 3\nbody[0] position\n0 0 0\n1 0 0\n2 0 0\nbody[0] orientation\n1 0 0 0\n1 0 0 0\n1 0 0 0\n\n"
                         "body[1] position\n0 0 0\n0 1 0\n0 2 0\nbody[1] orientation\n1 0 0 0\n-1 0 0 0\n1 0 0 0\n");
  for (int i = 0; i < 2; ++i)
    fs::copy_file(root + "/meshes/sphere.obj", root + "/meshes/body000" + std::to_string(i) + ".obj");
  const Scene s = import_text(root, scene_text(R"("motions": {"motfile": "meshes/two.mot", "fps": 10,
                                                  "transform": {"translate": [0, 0, 1]}},
                                                  "obstacles": "meshes/body%04d.obj")"))
                      .scene;
  ASSERT_EQ(s.obstacles.size(), 2u);
  const Motion& m1 = s.obstacles[1].motion;
  ASSERT_EQ(m1.keyframes.size(), 3u);
  EXPECT_DOUBLE_EQ(m1.keyframes[2].time, 0.2);
  EXPECT_EQ(m1.keyframes[2].translate, Eigen::Vector3d(0, 2, 1));
  EXPECT_NEAR(motion_pose(m1, 0.1).apply(Eigen::Vector3d::Zero()).y(), 1.0, 1e-12);
  EXPECT_NEAR(m1.keyframes[1].rotate_deg, 0.0, 1e-12);  // -q is the same rotation after cleanup
}
