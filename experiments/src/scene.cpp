#include "loom/experiments/scene.hpp"

#include <filesystem>

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {
void resolve(std::string& file, const std::string& dir, const std::string& key_path) {
  if (file.empty()) return;
  fs::path p(file);
  if (p.is_relative() && !dir.empty()) p = fs::path(dir) / p;
  if (!fs::exists(p)) throw ConfigError(key_path, "file not found: " + p.string());
  file = p.lexically_normal().string();
}
}  // namespace

Scene scene_from_json(const core::json& j, const std::string& file, const std::string& dir) {
  Scene s;
  try {
    core::read_params(j, s);
    for (std::size_t i = 0; i < s.cloths.size(); ++i)
      resolve(s.cloths[i].mesh, dir, "cloths[" + std::to_string(i) + "].mesh");
    for (std::size_t i = 0; i < s.obstacles.size(); ++i)
      resolve(s.obstacles[i].mesh, dir, "obstacles[" + std::to_string(i) + "].mesh");
  } catch (const ConfigError& e) {
    if (file.empty()) throw;
    throw ConfigError(file + ": " + e.key_path(), std::string(e.what()).substr(e.key_path().size() + 2));
  }
  s.file = file;
  s.dir = dir;
  return s;
}

Scene load_scene(const std::string& path) {
  core::json j = core::read_json_file(path);
  std::string dir = fs::path(path).parent_path().string();
  return scene_from_json(j, path, dir);
}

core::json scene_to_json(const Scene& s) { return core::params_to_json(s); }

std::vector<std::string> scene_parameter_docs() {
  Scene s;
  s.cloths.resize(1);
  core::DocVisitor d;
  visit(d, s);
  return d.lines;
}

}  // namespace loom::experiments
