#include "loom/experiments/cli.hpp"

#include <cstdlib>
#include <ostream>

#include "loom/core/errors.hpp"

namespace loom::experiments {

Args::Args(const std::vector<std::string>& argv, const std::map<std::string, bool>& flags) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string name = a.substr(a[1] == '-' ? 2 : 1);
      std::string value;
      auto eq = name.find('=');
      bool inline_value = eq != std::string::npos;
      if (inline_value) value = name.substr(eq + 1), name = name.substr(0, eq);
      auto it = flags.find(name);
      if (it == flags.end()) {
        std::string known;
        for (const auto& [k, _] : flags) known += (known.empty() ? "--" : ", --") + k;
        throw Error("unknown option '" + a + "'" + (known.empty() ? "" : " (known: " + known + ")"));
      }
      if (it->second && !inline_value) {
        if (i + 1 >= argv.size()) throw Error("option --" + name + " needs a value");
        value = argv[++i];
      }
      values_[name] = value;
    } else {
      positional_.push_back(a);
    }
  }
}

std::string Args::get(const std::string& flag, const std::string& fallback) const {
  auto it = values_.find(flag);
  return it == values_.end() ? fallback : it->second;
}

double Args::get_double(const std::string& flag, double fallback) const {
  auto it = values_.find(flag);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  double d = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end) throw Error("--" + flag + ": expected a number, got '" + it->second + "'");
  return d;
}

long Args::get_int(const std::string& flag, long fallback) const {
  auto it = values_.find(flag);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  long d = std::strtol(it->second.c_str(), &end, 10);
  if (end == it->second.c_str() || *end) throw Error("--" + flag + ": expected an integer, got '" + it->second + "'");
  return d;
}

const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      {"check", "loom check MESH.obj [--json] [--uv-scale S]",
       "run the invariant checker on a mesh (exit 0 clean, 1 violations, 2 unreadable)", cmd_check},
      {"validate", "loom validate SCENE.json [--resolved] [--format arcsim|loom] [--ignore-unsupported]",
       "validate a scene file, Loom's or ARCSim's (and print its resolved configuration)", cmd_validate},
      {"convert", "loom convert CONF.json -o SCENE.json [--ignore-unsupported] [--frames N]",
       "translate an ARCSim scene into the equivalent Loom scene (docs/SCENES.md, For ARCSim users)", cmd_convert},
      {"params", "loom params", "list every scene parameter with its default, unit and range", cmd_params},
      {"sheet", "loom sheet -o OUT.obj [--width W] [--height H] [--nx N] [--ny N] [--pattern uniform|alternating]",
       "write a rectangular sheet", cmd_sheet},
      {"primitive", "loom primitive sphere|box -o OUT.obj [--radius R --rings N --segments N | --size X,Y,Z]",
       "write an obstacle mesh (closed, outward facing)", cmd_primitive},
      {"run", "loom run SCENE.json --out DIR [--frames N] [--uniform] [--quiet] [--format arcsim|loom] [--ignore-unsupported]",
       "simulate a scene with adaptive remeshing and collisions (--uniform: fixed mesh at size_min): DIR/config.json, "
       "DIR/frames/NNNNN.obj, obstacle_K_NNNNN.obj, DIR/telemetry.jsonl, DIR/summary.json (exit 1 on a failure)",
       cmd_run},
      {"study", "loom study STUDY.json --out DIR [--jobs J] [--dry-run]",
       "run a study's variants in parallel processes (resumable); writes summary.csv and summary.md", cmd_study},
      {"compare", "loom compare RUN_A RUN_B [--json]",
       "compare two runs: vertices, time per frame, remeshing share, quality", cmd_compare},
      {"remesh", "loom remesh MESH.obj --size SPEC -o OUT.obj [--relax] [--json]",
       "remesh statically to an analytic size field (SPEC: h | hx,hy,deg | graded:h0,h1[,x0,x1])", cmd_remesh},
      {"quality", "loom quality MESH.obj [--size SPEC] [--json]",
       "mesh quality in material, world and metric space", cmd_quality},
      {"fuzz", "loom fuzz [--mesh sheet|hole|holes|two-components|M.obj] --ops N --seed S",
       "random splits, flips and collapses under the invariant checker (exit 0 clean, 1 violation)", cmd_fuzz},
      {"render", "loom render RUN_DIR [--frames K,...] [--count N] [--size WxH] [--tile WxH] [--view x,y,z] [--wire] [--size-range MIN,MAX] [--fit cloth|all] [--no-montage] [--no-plots]",
       "render frames of a run to RUN_DIR/render/NNNNN.png, a montage and telemetry plots (headless)", cmd_render},
      {"ccd", "loom ccd DIR... [--tolerance T] [--max-boxes N] [--exact-only] [--list]",
       "run the CCD benchmark queries; exit 1 on any false negative", cmd_ccd},
  };
  return table;
}

int run_cli(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto usage = [&](std::ostream& os) {
    os << "usage: loom COMMAND [ARGS]\n\ncommands:\n";
    for (const auto& c : commands()) os << "  " << c.usage << "\n      " << c.summary << "\n";
  };
  if (argv.empty() || argv[0] == "help" || argv[0] == "--help" || argv[0] == "-h") {
    usage(argv.empty() ? err : out);
    return argv.empty() ? 2 : 0;
  }
  for (const auto& c : commands()) {
    if (c.name != argv[0]) continue;
    std::vector<std::string> rest(argv.begin() + 1, argv.end());
    try {
      return c.run(rest, out, err);
    } catch (const std::exception& e) {
      err << "loom " << c.name << ": error: " << e.what() << "\n";
      return 2;
    }
  }
  err << "loom: unknown command '" << argv[0] << "'\n";
  usage(err);
  return 2;
}

}  // namespace loom::experiments
