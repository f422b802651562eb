// loom convert CONF.json -o SCENE.json: an ARCSim scene as the equivalent Loom scene.
#include <filesystem>
#include <ostream>

#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/arcsim.hpp"
#include "loom/experiments/cli.hpp"

namespace loom::experiments {

namespace fs = std::filesystem;

namespace {
// File names relative to the folder of the written scene (Loom resolves them against it).
void relativise(std::string& file, const fs::path& dir) {
  if (file.empty()) return;
  file = fs::relative(fs::absolute(file), fs::absolute(dir)).generic_string();
}
}  // namespace

ArcsimImportOptions arcsim_options(const Args& args) {
  ArcsimImportOptions opt;
  opt.ignore_unsupported = args.has("ignore-unsupported");
  opt.apply_collision_stiffness = args.has("arcsim-collision-stiffness");
  if (args.has("frames")) opt.frames_if_endless = static_cast<int>(args.get_int("frames", -1));
  return opt;
}

SceneFormat scene_format(const Args& args) {
  const std::string f = args.get("format", "auto");
  if (f == "auto") return SceneFormat::Auto;
  if (f == "loom") return SceneFormat::Loom;
  if (f == "arcsim") return SceneFormat::Arcsim;
  throw Error("--format: expected arcsim, loom or auto, got '" + f + "'");
}

void print_import(const std::string& command, const ArcsimImport& imp, std::ostream& out, std::ostream& err) {
  out << command << ": " << imp.scene.file << " is an ARCSim scene; read as " << imp.scene.cloths.size()
      << " cloth(s), " << imp.scene.obstacles.size() << " obstacle(s), " << imp.scene.handles.size() << " handle(s), "
      << imp.scene.end_frame << " frames";
  if (!imp.warnings.empty()) out << " (" << imp.warnings.size() << " warning(s))";
  if (!imp.ignored.empty()) out << "; " << imp.ignored.size() << " unsupported feature(s) ignored";
  out << "\n";
  for (const auto& w : imp.warnings) err << command << ": warning: " << w << "\n";
  for (const auto& w : imp.ignored) err << command << ": ignored: " << w << "\n";
}

int cmd_convert(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"o", true}, {"out", true}, {"ignore-unsupported", false}, {"frames", true},
                   {"arcsim-collision-stiffness", false}});
  const std::string target = args.get("o", args.get("out"));
  if (args.positional().size() != 1 || target.empty())
    throw Error("usage: loom convert CONF.json -o SCENE.json [--ignore-unsupported] [--frames N]");
  const ArcsimImport imp = import_arcsim_scene(args.positional()[0], arcsim_options(args));
  print_import("loom convert", imp, out, err);
  Scene s = imp.scene;
  const fs::path dir = fs::path(target).parent_path().empty() ? fs::path(".") : fs::path(target).parent_path();
  for (auto& c : s.cloths) {
    relativise(c.mesh, dir);
    relativise(c.material.data, dir);
  }
  for (auto& o : s.obstacles) relativise(o.mesh, dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir.string() + ": " + ec.message());
  core::json j = scene_to_json(s);
  core::write_file_atomic(target, j.dump(2) + "\n");
  out << "loom convert: wrote " << target << "\n";
  return 0;
}

}  // namespace loom::experiments
