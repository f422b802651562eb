// Scene files: strict parsing with key paths, suggestions, type and range checks, resolved output.
#include <gtest/gtest.h>

#include <filesystem>

#include "loom/core/errors.hpp"
#include "loom/experiments/scene.hpp"
#include "test_support.hpp"

using namespace loom;
using namespace loom::experiments;

namespace {

Scene parse(const std::string& text) { return scene_from_json(core::parse_json_text(text, "s.json"), "s.json", ""); }

// Expects a ConfigError whose key path is `path` and whose message contains `needle`.
void expect_config_error(const std::string& text, const std::string& path, const std::string& needle) {
  try {
    parse(text);
    FAIL() << "accepted: " << text;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key_path(), "s.json: " + path) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

const std::string kSheet = R"({"cloths": [{"sheet": {"nx": 4, "ny": 4}}]})";

}  // namespace

TEST(Scene, DefaultsAndValues) {
  Scene s = parse(R"({"cloths": [{"sheet": {"width": 2, "nx": 3}, "remesh": {"sizing": {"size_min": 0.02,
      "criteria": {"compression": false}}}, "material": {"strain_limits": {"enabled": true, "max": 1.1}}}],
      "gravity": [0, -9.8, 0], "end_frame": 7})");
  ASSERT_EQ(s.cloths.size(), 1u);
  EXPECT_EQ(s.cloths[0].sheet.width, 2.0);
  EXPECT_EQ(s.cloths[0].sheet.nx, 3);
  EXPECT_EQ(s.cloths[0].sheet.ny, 10);  // default
  EXPECT_TRUE(s.cloths[0].sheet_given);
  EXPECT_EQ(s.cloths[0].remesh.sizing.size_min, 0.02);
  EXPECT_EQ(s.cloths[0].remesh.sizing.size_max, 0.2);
  EXPECT_FALSE(s.cloths[0].remesh.sizing.criteria.compression);
  EXPECT_TRUE(s.cloths[0].remesh.sizing.criteria.velocity);
  EXPECT_TRUE(s.cloths[0].material.strain_limits.enabled);
  EXPECT_EQ(s.cloths[0].material.strain_limits.max, 1.1);
  EXPECT_EQ(s.gravity.y(), -9.8);
  EXPECT_EQ(s.end_frame, 7);
  EXPECT_EQ(s.frame_steps, 8);
}

TEST(Scene, MisspeltKeyIsRejectedWithPathAndSuggestion) {
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"size_mni": 0.1}}}]})",
                      "cloths[0].remesh.sizing.size_mni", "did you mean 'size_min'?");
  expect_config_error(R"({"clothes": []})", "clothes", "did you mean 'cloths'?");
  expect_config_error(R"({"cloths": [{"sheet": {}, "materail": {}}]})", "cloths[0].materail", "did you mean 'material'?");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "zzzzzzzz": 1})", "zzzzzzzz", "unknown key");
}

TEST(Scene, WrongTypesAreRejected) {
  expect_config_error(R"({"cloths": [{"sheet": {"nx": "ten"}}]})", "cloths[0].sheet.nx", "expected an integer");
  expect_config_error(R"({"cloths": [{"sheet": {"nx": 2.5}}]})", "cloths[0].sheet.nx", "expected an integer");
  expect_config_error(R"({"cloths": {"sheet": {}}})", "cloths", "expected an array");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "gravity": [0, 1]})", "gravity", "array of 3 numbers");
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"enabled": 1}}]})", "cloths[0].remesh.enabled", "true or false");
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"combine": "mx"}}}]})",
                      "cloths[0].remesh.sizing.combine", "did you mean 'max'?");
}

TEST(Scene, OutOfRangeValuesAreRejected) {
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"size_min": -0.01}}}]})",
                      "cloths[0].remesh.sizing.size_min", "out of range");
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"size_min": 0.5, "size_max": 0.1}}}]})",
                      "cloths[0].remesh.sizing.size_min", "exceeds size_max");
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"aspect_min": 0}}}]})",
                      "cloths[0].remesh.sizing.aspect_min", "(0, 1]");
  expect_config_error(R"({"cloths": [{"sheet": {}, "remesh": {"sizing": {"aspect_min": 1.5}}}]})",
                      "cloths[0].remesh.sizing.aspect_min", "out of range");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "frame_time": 0})", "frame_time", "out of range");
  expect_config_error(R"({"cloths": [{"sheet": {"width": -1}}]})", "cloths[0].sheet.width", "out of range");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "collision": {"separation_rounds": 0}})",
                      "collision.separation_rounds", "out of range");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "collision": {"self_pairs_interior_only": 2}})",
                      "collision.self_pairs_interior_only", "true or false");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "collision": {"self_edge_pair_normal_cosine": 1.5}})",
                      "collision.self_edge_pair_normal_cosine", "out of range");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "collision": {"self_edge_pair_normal_cosine": -0.1}})",
                      "collision.self_edge_pair_normal_cosine", "out of range");
}

TEST(Scene, StructuralErrors) {
  expect_config_error(R"({"cloths": []})", "cloths", "at least one cloth");
  expect_config_error(R"({"cloths": [{}]})", "cloths[0].mesh", "exactly one of");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"cloth": 3, "vertices": [0]}]})", "handles",
                      "names cloth 3");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"cloth": 0}]})", "handles[0].vertices",
                      "selects vertices");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"vertices": [0], "motion": {"keyframes":
      [{"time": 1}, {"time": 0.5}]}}]})", "handles[0].motion.keyframes", "must increase");
  // A zero rotation axis with a non-zero angle would silently drop the rotation.
  expect_config_error(R"({"cloths": [{"sheet": {}, "transform": {"rotate_axis": [0, 0, 0], "rotate_deg": 30}}]})",
                      "cloths[0].transform.rotate_axis", "zero rotation axis");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"vertices": [0], "motion": {"keyframes":
      [{"time": 1, "rotate_axis": [0, 0, 0], "rotate_deg": 5}]}}]})", "handles[0].motion.keyframes[0].rotate_axis",
                      "zero rotation axis");
  // Keyframe scale and velocity belong to catmull_rom motions.
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"vertices": [0], "motion": {"keyframes":
      [{"time": 1, "scale": 2}]}}]})", "handles[0].motion.keyframes", "need interpolation catmull_rom");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"vertices": [0], "fade_time": 1}]})",
                      "handles[0].fade_time", "only soft handles can fade");
  expect_config_error(R"({"cloths": [{"sheet": {}}], "handles": [{"vertices": [0], "start_time": 2, "end_time": 1}]})",
                      "handles[0].start_time", "start_time exceeds end_time");
}

TEST(Scene, MissingMeshFileIsNamed) {
  std::string dir = test::temp_dir();
  std::string path = test::write_text(dir, "scene.json", R"({"cloths": [{"mesh": "missing.obj"}]})");
  try {
    load_scene(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cloths[0].mesh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.obj"), std::string::npos) << e.what();
  }
}

TEST(Scene, JsonSyntaxErrorGivesLine) {
  std::string dir = test::temp_dir();
  std::string path = test::write_text(dir, "bad.json", "{\n  \"cloths\": [\n    {\"sheet\": {},}\n  ]\n}\n");
  try {
    load_scene(path);
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
  }
}

TEST(Scene, ResolvedConfigurationRoundTrips) {
  Scene s = parse(R"({"cloths": [{"sheet": {"nx": 5, "holes": [{"min": [0.1, 0.1], "max": [0.2, 0.2]}]},
      "remesh": {"sizing": {"combine": "sum"}}}], "obstacles": [], "wind": {"velocity": [1, 0, 0]}})");
  core::json j = scene_to_json(s);
  EXPECT_EQ(j["cloths"][0]["remesh"]["sizing"]["combine"], "sum");
  EXPECT_EQ(j["cloths"][0]["remesh"]["sizing"]["size_min"], 0.01);
  EXPECT_EQ(j["frame_steps"], 8);
  Scene t = scene_from_json(j, "", "");
  EXPECT_EQ(scene_to_json(t), j);
}

TEST(Scene, ShippedScenesAreValid) {
  namespace fs = std::filesystem;
  int n = 0;
  for (const auto& e : fs::directory_iterator(test::source_dir() + "/experiments/scenes")) {
    if (e.path().extension() != ".json") continue;
    EXPECT_NO_THROW(load_scene(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GT(n, 0);
}

TEST(Scene, EveryParameterIsDocumented) {
  auto docs = scene_parameter_docs();
  auto has = [&](const std::string& key) {
    for (const auto& l : docs)
      if (l.rfind(key + "  default", 0) == 0) return true;
    return false;
  };
  EXPECT_TRUE(has("cloths[].remesh.sizing.size_min"));
  EXPECT_TRUE(has("cloths[].remesh.sizing.criteria.compression"));
  EXPECT_TRUE(has("cloths[].material.strain_limits.max"));
  EXPECT_TRUE(has("collision.repulsion_thickness"));
  EXPECT_TRUE(has("frame_steps"));
}
