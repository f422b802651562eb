// loom validate SCENE.json, loom params, loom sheet: scene files and generated meshes.
#include <cstdio>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/primitives.hpp"
#include "loom/core/sheet.hpp"
#include "loom/experiments/arcsim.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/collision_stage.hpp"
#include "loom/experiments/sim/remesh_stage.hpp"
#include "loom/experiments/sim/simulation.hpp"

namespace loom::experiments {

namespace {
// Everything `loom run` builds before its first step (cloth meshes, materials, handles, the
// obstacles and their surfaces), built and dropped, so that a scene validate accepts is one run
// starts; failures name the scene file.
void check_startup(const Scene& s, const std::string& file) {
  try {
    Simulation sim(s);
    CollisionStage collisions(sim.scene());
    RemeshStage remeshing(sim.scene(), collisions.obstacles(), false);
  } catch (const ConfigError& e) {
    if (e.key_path().rfind(file, 0) == 0) throw;
    throw ConfigError(file + ": " + e.key_path(), std::string(e.what()).substr(e.key_path().size() + 2));
  } catch (const Error& e) {
    if (std::string(e.what()).rfind(file, 0) == 0) throw;
    throw Error(file + ": " + e.what());
  }
}
}  // namespace

int cmd_validate(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"resolved", false}, {"format", true}, {"ignore-unsupported", false}, {"arcsim-collision-stiffness", false}, {"frames", true}});
  if (args.positional().size() != 1)
    throw Error("usage: loom validate SCENE.json [--resolved] [--format arcsim|loom] [--ignore-unsupported]");
  try {
    ArcsimImport imp;
    bool arcsim = false;
    Scene s = load_any_scene(args.positional()[0], scene_format(args), arcsim_options(args), &imp, &arcsim);
    if (arcsim) print_import("loom validate", imp, args.has("resolved") ? err : out, err);
    check_startup(s, args.positional()[0]);
    if (args.has("resolved"))
      out << scene_to_json(s).dump(2) << "\n";
    else
      out << "ok: " << s.file << ": " << s.cloths.size() << " cloth(s), " << s.obstacles.size()
          << " obstacle(s), " << s.handles.size() << " handle(s)\n";
    return 0;
  } catch (const Error& e) {
    err << "loom validate: " << e.what() << "\n";
    return 1;
  }
}

int cmd_params(const std::vector<std::string>& argv, std::ostream& out, std::ostream&) {
  Args args(argv, {});
  for (const auto& line : scene_parameter_docs()) out << line << "\n";
  return 0;
}

int cmd_sheet(const std::vector<std::string>& argv, std::ostream& out, std::ostream&) {
  Args args(argv, {{"o", true}, {"width", true}, {"height", true}, {"nx", true}, {"ny", true}, {"pattern", true},
                   {"max-faces", true}});
  if (!args.has("o"))
    throw Error("usage: loom sheet -o OUT.obj [--width W] [--height H] [--nx N] [--ny N] [--pattern P] [--max-faces N]");
  core::SheetSpec spec;
  const long max_faces = args.get_int("max-faces", spec.max_faces);  // make_sheet refuses above it
  if (max_faces < 1 || max_faces > std::numeric_limits<int>::max())
    throw Error("--max-faces: expected a triangle count from 1 to " + std::to_string(std::numeric_limits<int>::max()) +
                ", got " + std::to_string(max_faces));
  spec.max_faces = static_cast<int>(max_faces);
  const long nx = args.get_int("nx", spec.nx), ny = args.get_int("ny", spec.ny);
  if (nx < 1 || ny < 1 || nx > std::numeric_limits<int>::max() || ny > std::numeric_limits<int>::max())
    throw Error("--nx, --ny: expected cell counts from 1 to " + std::to_string(std::numeric_limits<int>::max()) +
                ", got " + std::to_string(nx) + " x " + std::to_string(ny));
  spec.width = args.get_double("width", spec.width);
  spec.height = args.get_double("height", spec.height);
  spec.nx = static_cast<int>(nx);
  spec.ny = static_cast<int>(ny);
  std::string pattern = args.get("pattern", "alternating");
  if (pattern == "uniform") spec.pattern = core::DiagonalPattern::Uniform;
  else if (pattern != "alternating") throw Error("--pattern: expected 'uniform' or 'alternating', got '" + pattern + "'");
  core::ClothMesh mesh = core::build_cloth_mesh(core::make_sheet(spec));
  core::write_obj(mesh, args.get("o"));
  out << "wrote " << args.get("o") << " (" << mesh.num_vertices() << " vertices, " << mesh.num_faces() << " faces)\n";
  return 0;
}

}  // namespace loom::experiments

namespace loom::experiments {

int cmd_primitive(const std::vector<std::string>& argv, std::ostream& out, std::ostream&) {
  Args args(argv, {{"o", true}, {"radius", true}, {"rings", true}, {"segments", true}, {"size", true}, {"max-faces", true}});
  const char* usage =
      "usage: loom primitive sphere|box -o OUT.obj [--radius R --rings N --segments N [--max-faces N] | --size X,Y,Z]";
  if (args.positional().size() != 1 || !args.has("o")) throw Error(usage);
  core::TriangleSoup s;
  if (args.positional()[0] == "sphere") {
    auto count = [&](const char* flag, long fallback) {
      const long v = args.get_int(flag, fallback);
      if (v < 1 || v > std::numeric_limits<int>::max())
        throw Error(std::string("--") + flag + ": expected a count from 1 to " +
                    std::to_string(std::numeric_limits<int>::max()) + ", got " + std::to_string(v));
      return static_cast<int>(v);
    };
    const long max_faces = args.get_int("max-faces", core::default_max_faces);
    if (max_faces < 1) throw Error("--max-faces: expected a positive triangle count, got " + std::to_string(max_faces));
    s = core::make_sphere(args.get_double("radius", 0.5), count("rings", 24), count("segments", 48), max_faces);
  } else if (args.positional()[0] == "box") {
    Eigen::Vector3d e(1, 1, 1);
    std::string spec = args.get("size", "1,1,1");
    if (std::sscanf(spec.c_str(), "%lf,%lf,%lf", &e.x(), &e.y(), &e.z()) != 3)
      throw Error("--size: expected X,Y,Z, got '" + spec + "'");
    s = core::make_box(e);
  } else {
    throw Error(usage);
  }
  std::ostringstream os;
  os << std::setprecision(17);
  for (const auto& p : s.x) os << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const auto& t : s.tris) os << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  core::write_file_atomic(args.get("o"), os.str());
  out << "wrote " << args.get("o") << " (" << s.x.size() << " vertices, " << s.tris.size() << " faces)\n";
  return 0;
}

}  // namespace loom::experiments
