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
      if (!it->second && inline_value) throw Error("option --" + name + " takes no value (got '" + a + "')");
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
       "run the invariant checker on a mesh (exit 0 clean, 1 violations, 2 unreadable)", cmd_check,
       "  --json         print the report as JSON\n"
       "  --uv-scale S   material metres per vt unit (positive, finite; default 1)\n"},
      {"validate", "loom validate SCENE.json [--resolved] [--format arcsim|loom] [--ignore-unsupported]",
       "validate a scene file, Loom's or ARCSim's (and print its resolved configuration)", cmd_validate,
       "  --resolved             print the resolved configuration (every default filled in) as JSON\n"
       "  --format F             arcsim, loom or auto (default: auto, from the file's contents)\n"
       "  --ignore-unsupported   accept an ARCSim scene whose unsupported features would be refused\n"
       "  --arcsim-collision-stiffness   keep ARCSim's collision stiffness (ARCSim scenes)\n"
       "  --frames N             length of an endless ARCSim scene\n"},
      {"convert", "loom convert CONF.json -o SCENE.json [--ignore-unsupported] [--frames N]",
       "translate an ARCSim scene into the equivalent Loom scene (docs/SCENES.md, For ARCSim users)", cmd_convert,
       "  -o, --out FILE         the Loom scene to write\n"
       "  --ignore-unsupported   convert even when features are unsupported (they are listed)\n"
       "  --frames N             length of an endless ARCSim scene\n"
       "  --arcsim-collision-stiffness   keep ARCSim's collision stiffness\n"},
      {"params", "loom params", "list every scene parameter with its default, unit and range", cmd_params, ""},
      {"sheet", "loom sheet -o OUT.obj [--width W] [--height H] [--nx N] [--ny N] [--pattern uniform|alternating] [--max-faces N]",
       "write a rectangular sheet", cmd_sheet,
       "  -o FILE          the OBJ file to write\n"
       "  --width W        width in m\n"
       "  --height H       height in m\n"
       "  --nx N, --ny N   squares along x and y\n"
       "  --pattern P      diagonals: uniform or alternating (default)\n"},
      {"primitive", "loom primitive sphere|box -o OUT.obj [--radius R --rings N --segments N [--max-faces N] | --size X,Y,Z]",
       "write an obstacle mesh (closed, outward facing)", cmd_primitive,
       "  -o FILE          the OBJ file to write\n"
       "  --radius R       sphere radius in m (default 0.5)\n"
       "  --rings N        sphere rings (default 24)\n"
       "  --segments N     sphere segments (default 48)\n"
       "  --max-faces N    refuse a sphere of more triangles, 2 x segments x (rings - 1) (default 4000000)\n"
       "  --size X,Y,Z     box extents in m (default 1,1,1)\n"},
      {"run", "loom run SCENE.json --out DIR [--frames N] [--uniform] [--quiet] [--overwrite | --resume] "
              "[--checkpoint-every K] [--vtk] [--threads N] [--format arcsim|loom] [--ignore-unsupported]",
       "simulate a scene with adaptive remeshing and collisions (--uniform: fixed mesh at size_min): DIR/config.json, "
       "DIR/frames/NNNNN.obj, obstacle_K_NNNNN.obj, DIR/telemetry.jsonl, DIR/summary.json, DIR/checkpoint.bin "
       "(exit 1 on a failure; SIGINT/SIGTERM stop after the current frame, exit 128 + signal)",
       cmd_run,
       "  --out DIR              the run folder to write (refused when it holds a run, unless --overwrite or --resume)\n"
       "  --overwrite            remove the run in DIR (other files stay) and start again\n"
       "  --resume               continue the run in DIR from its checkpoint, bit for bit (from frame 0 without one)\n"
       "  --checkpoint-every K   write DIR/checkpoint.bin every K frames (default 1; 0: only when stopped by a signal)\n"
       "  --vtk                  also write ParaView files per frame: DIR/vtk/clothC_NNNNN.vtp, obstacleK_NNNNN.vtp,\n"
       "                         clothC.pvd, obstacleK.pvd (fields: loom help export)\n"
       "  --frames N             simulate N frames (default: the scene's end_frame)\n"
       "  --uniform              no adaptive remeshing: a fixed mesh at size_min\n"
       "  --quiet                no progress bar\n"
       "  --threads N            threads of the parallel loops, N >= 1 (default: the scene's `threads`, else every\n"
       "                         core); the results do not depend on it\n"
       "  --format F             arcsim, loom or auto (default auto)\n"
       "  --ignore-unsupported   run an ARCSim scene despite unsupported features\n"
       "  --arcsim-collision-stiffness   keep ARCSim's collision stiffness\n"},
      {"export", "loom export RUN_DIR --vtk [--out VTK_DIR] [--overwrite]",
       "write an existing run as ParaView files (what loom run --vtk writes, but with frame-averaged velocities): "
       "RUN_DIR/vtk/clothC_NNNNN.vtp and obstacleK_NNNNN.vtp (VTK XML PolyData) and one .pvd time series per object",
       cmd_export,
       "  --vtk           write VTK XML PolyData (.vtp) frames and .pvd collections (the only format)\n"
       "  --out VTK_DIR   the folder to write (default RUN_DIR/vtk)\n"
       "  --overwrite     replace the .vtp/.pvd files already in that folder (refused otherwise)\n"
       "fields per face: material_size (sqrt(2A) of the material triangle, m), material_anisotropy (its shape's\n"
       "  sigma1/sigma2), stretch_max, stretch_min (principal stretches world/material), min_angle_material_deg,\n"
       "  min_angle_world_deg; loom run --vtk on remeshed cloths adds sizing_length_min, sizing_length_max (m) and\n"
       "  sizing_anisotropy of the face's sizing tensor\n"
       "fields per vertex: material_coordinates (m); velocity (loom run --vtk: the simulation's, m/s) or\n"
       "  velocity_frame_average (loom export: frames store no velocities, so the world position minus that of the\n"
       "  same material point in the previous frame, over the time between them; frame 0 uses the next frame)\n"
       "obstacles: velocity_frame_average per vertex, from the scene's motion (config.json)\n"},
      {"study", "loom study STUDY.json --out DIR [--jobs J] [--dry-run] [--backend local|slurm [--wait] | --collect]",
       "run a study's variants in parallel processes or as one Slurm job array (resumable); writes summary.csv and "
       "summary.md", cmd_study,
       "  --out DIR         the study folder (a rerun resumes it)\n"
       "  --jobs J          variants run at once (Slurm: array tasks at once, --array=...%J; default no limit)\n"
       "  --dry-run         list the variants without running them\n"
       "  --backend B       local (default): child processes here; slurm: submit the runs not completed as one\n"
       "                    job array (sbatch), DIR/slurm/ holds the script and manifest; again when all finished:\n"
       "                    nothing submitted, the summary written\n"
       "  --collect         gather finished Slurm runs into the summary; the others are listed (exit 1)\n"
       "  --wait            with --backend slurm: wait for the array, then collect\n"},
      {"compare", "loom compare RUN_A RUN_B [--json] [--distance [--frames K,...]]",
       "compare two runs: vertices, time per frame, remeshing share, quality; --distance: Hausdorff and mean "
       "distance between the cloth surfaces", cmd_compare,
       "  --json         print the comparison as JSON\n"
       "  --distance     per shared frame and cloth: symmetric Hausdorff distance (exact, certified to 1e-6 of\n"
       "                 the bounding-box diagonal) and area-weighted mean distance, and their maxima over frames\n"
       "  --frames K,... only these frames (each must exist in both runs)\n"},
      {"remesh", "loom remesh MESH.obj --size SPEC -o OUT.obj [--no-improve] [--smooth-sweeps N] [--swap-sweeps N] [--max-faces N] [--json]",
       "remesh statically to an analytic size field (SPEC: h | hx,hy,deg | graded:h0,h1[,x0,x1])", cmd_remesh,
       "  --size SPEC   h, hx,hy,deg or graded:h0,h1[,x0,x1] (sizes in m)\n"
       "  -o FILE       the remeshed OBJ to write\n"
       "  --no-improve  no quality passes (smoothing, corner splits, worst-element collapses, quality swaps;\n"
       "                remesh.improve)\n"
       "  --smooth-sweeps N  smoothing sweeps (default 8; 0 off, and with it the corner splits)\n"
       "  --swap-sweeps N    quality-swap sweeps (default 2; 0 off)\n"
       "  --json        print the statistics as JSON\n"},
      {"quality", "loom quality MESH.obj [--size SPEC] [--json]",
       "mesh quality in material, world and metric space", cmd_quality,
       "  --size SPEC   measure edges in this size field's metric too\n"
       "  --json        print the report as JSON\n"},
      {"fuzz", "loom fuzz [--mesh sheet|hole|holes|two-components|seamed|M.obj] [--faces N] [--ops N] [--seed S] [--check-every K] [--json]",
       "random splits, flips, collapses and vertex relocations, mostly legal ones chosen by a metric, the face count oscillating around "
       "its start; checked: the touched star after each performed op, the op's neighbourhood and the element counts "
       "bit for bit unchanged after each refused op, the whole mesh every K ops and at the end (exit 0 clean, 1 violation)",
       cmd_fuzz,
       "  --mesh M         the starting mesh: sheet, hole, holes, two-components (default hole) or an OBJ file\n"
       "  --faces N        refine a named mesh to at least N faces (default 10000)\n"
       "  --ops N          operations attempted, refused ones included (default 1000)\n"
       "  --seed S         random seed (non-negative, default 1); a run is deterministic for a seed\n"
       "  --check-every K  the whole-mesh invariant checker every K ops (default 1000; 0: at the end only)\n"
       "  --json           print the counts (per kind: performed, refused and why) as JSON\n"},
      {"render", "loom render RUN_DIR [--frames K,...] [--count N] [--size WxH] [--tile WxH] [--view x,y,z] [--wire] [--size-range MIN,MAX] [--fit cloth|all] [--no-montage] [--no-plots]",
       "render frames of a run to RUN_DIR/render/NNNNN.png, a montage and telemetry plots (headless)", cmd_render,
       "  --frames K,...        frames to render\n"
       "  --count N             render N frames spread over the run\n"
       "  --size WxH            picture size in pixels\n"
       "  --tile WxH            montage tile size\n"
       "  --view x,y,z          viewing direction\n"
       "  --wire                draw the mesh's edges\n"
       "  --size-range MIN,MAX  edge-size colour scale in m\n"
       "  --fit F               auto, cloth or all: what the camera frames\n"
       "  --no-montage          no montage picture\n"
       "  --no-plots            no telemetry plots\n"},
      {"ccd", "loom ccd DIR... [--tolerance T] [--max-boxes N] [--exact-only] [--list]",
       "run the CCD benchmark queries; exit 1 on any false negative", cmd_ccd,
       "  --tolerance T   the CCD tolerance\n"
       "  --max-boxes N   the box budget per query\n"
       "  --exact-only    exact predicates only\n"
       "  --list          list the query files found\n"},
  };
  return table;
}

void print_command_help(const Command& c, std::ostream& out) {
  out << "usage: " << c.usage << "\n\n" << c.summary << "\n";
  out << "\noptions:\n" << (c.options.empty() ? std::string("  (none)\n") : c.options)
      << "  -h, --help     print this help\n";
}

int run_cli(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  auto usage = [&](std::ostream& os) {
    os << "usage: loom COMMAND [ARGS]   (loom help COMMAND: a command's options)\n\ncommands:\n";
    for (const auto& c : commands()) os << "  " << c.usage << "\n      " << c.summary << "\n";
  };
  auto find = [](const std::string& name) -> const Command* {
    for (const auto& c : commands())
      if (c.name == name) return &c;
    return nullptr;
  };
  auto names = [] {
    std::string all;
    for (const auto& c : commands()) all += (all.empty() ? "" : ", ") + c.name;
    return all;
  };
  if (argv.empty() || argv[0] == "help" || argv[0] == "--help" || argv[0] == "-h") {
    if (argv.size() >= 2 && argv[0] == "help") {
      const Command* c = find(argv[1]);
      if (!c) {
        err << "loom help: unknown command '" << argv[1] << "' (commands: " << names() << ")\n";
        return 2;
      }
      print_command_help(*c, out);
      return 0;
    }
    usage(argv.empty() ? err : out);
    return argv.empty() ? 2 : 0;
  }
  const Command* c = find(argv[0]);
  if (!c) {
    err << "loom: unknown command '" << argv[0] << "'\n";
    usage(err);
    return 2;
  }
  std::vector<std::string> rest(argv.begin() + 1, argv.end());
  for (const auto& a : rest)
    if (a == "--help" || a == "-h") {
      print_command_help(*c, out);
      return 0;
    }
  try {
    return c->run(rest, out, err);
  } catch (const std::exception& e) {
    err << "loom " << c->name << ": error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace loom::experiments
