// Study files: reading and expansion into concrete runs.
#include <filesystem>
#include <set>

#include "loom/experiments/scene.hpp"
#include "loom/experiments/study/key_path.hpp"
#include "loom/experiments/study/study.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

StudySpec load_study(const std::string& path) {
  core::json j = core::read_json_file(path);
  StudySpec s;
  try {
    core::read_params(j, s);
    check_static_variants(s.static_remesh);
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.key_path(), std::string(e.what()).substr(e.key_path().size() + 2));
  }
  return s;
}

namespace {

// File paths in the variant's scene (every cloth's and obstacle's `mesh`, every cloth's
// `material.data`) become absolute, since the variant's scene file lives elsewhere.
void absolutise_paths(core::json& scene, const fs::path& dir) {
  const auto absolutise = [&](core::json& holder, const char* key) {
    if (!holder.is_object() || !holder.contains(key) || !holder[key].is_string()) return;
    const fs::path p(holder[key].get<std::string>());
    if (!p.empty() && p.is_relative()) holder[key] = fs::absolute(dir / p).lexically_normal().string();
  };
  for (const char* list : {"cloths", "obstacles"}) {
    if (!scene.contains(list) || !scene[list].is_array()) continue;
    for (auto& item : scene[list]) {
      absolutise(item, "mesh");
      if (item.is_object() && item.contains("material")) absolutise(item["material"], "data");
    }
  }
}

std::string value_label(const core::json& v) {
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-') c = '_';
  return s;
}

void check_name(const std::string& name) {
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.' && c != '=')
      throw ConfigError("variants", "variant name '" + name + "' may hold only letters, digits and _ - . =");
}

}  // namespace

std::vector<StudyRun> expand_study(const StudySpec& spec, const std::string& study_dir) {
  std::vector<StudyRun> runs;
  std::set<std::string> ids;
  static const char* kCriteria[] = {"curvature_dihedral", "curvature_normals", "compression", "velocity", "obstacle"};
  for (const auto& scene_rel : spec.scenes) {
    fs::path scene_path = fs::path(scene_rel).is_relative() ? fs::path(study_dir) / scene_rel : fs::path(scene_rel);
    if (!fs::exists(scene_path)) throw ConfigError("scenes", "scene file not found: " + scene_path.string());
    core::json base = core::read_json_file(scene_path.string());
    absolutise_paths(base, scene_path.parent_path());
    if (spec.frames >= 0) base["end_frame"] = spec.frames;
    std::string stem = scene_path.stem().string();

    std::vector<VariantSpec> variants;
    if (spec.baseline) variants.push_back({"baseline", core::json::object(), false});
    if (spec.uniform) variants.push_back({"uniform", core::json::object(), true});
    if (spec.ablate_criteria)
      for (const char* c : kCriteria)
        variants.push_back({std::string("no_") + c,
                            {{std::string("cloths[*].remesh.sizing.criteria.") + c, false}}, false});
    if (spec.compare_combine)
      variants.push_back({"combine_sum", {{"cloths[*].remesh.sizing.combine", "sum"}}, false});
    for (const auto& v : spec.variants) variants.push_back(v);
    for (const auto& sw : spec.sweeps) {
      std::string leaf = sw.key.substr(sw.key.find_last_of('.') + 1);
      for (const auto& value : sw.values) variants.push_back({leaf + "=" + value_label(value), {{sw.key, value}}, false});
    }

    const std::size_t first_run = runs.size();
    for (const auto& v : variants)
      for (int rep = 1; rep <= spec.repeat; ++rep) {
      check_name(v.name);
      StudyRun r;
      r.base_variant = v.name;
      r.variant = spec.repeat > 1 ? v.name + "-r" + std::to_string(rep) : v.name;
      r.id = stem + "__" + r.variant;
      r.scene_file = scene_path.string();
      r.uniform = v.uniform;
      r.scene = base;
      if (!v.set.is_object()) throw ConfigError("variants." + v.name + ".set", "expected an object of key path -> value");
      for (auto it = v.set.begin(); it != v.set.end(); ++it) {
        try {
          if (set_by_key_path(r.scene, it.key(), it.value()) == 0)
            throw ConfigError(it.key(), "matched nothing in the scene");
        } catch (const ConfigError& e) {
          throw ConfigError("variant " + v.name + " of " + stem + ": " + e.key_path(),
                            std::string(e.what()).substr(e.key_path().size() + 2));
        }
      }
      try {
        scene_from_json(r.scene, "", "");  // the variant must be a valid scene
      } catch (const ConfigError& e) {
        throw ConfigError("variant " + v.name + " of " + stem + ": " + e.key_path(),
                          std::string(e.what()).substr(e.key_path().size() + 2));
      }
      if (!ids.insert(r.id).second) throw ConfigError("variants", "two variants are named '" + r.id + "'");
      runs.push_back(std::move(r));
      }
    assign_distance_references(spec.distance, stem, runs, first_run);
  }
  return runs;
}

}  // namespace loom::experiments
