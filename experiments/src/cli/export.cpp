// loom export RUN_DIR --vtk [--out VTK_DIR] [--overwrite]: ParaView files of an existing run.
#include <ostream>

#include "loom/core/errors.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/experiments/export/run_export.hpp"

namespace loom::experiments {

int cmd_export(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"vtk", false}, {"out", true}, {"overwrite", false}});
  if (args.positional().size() != 1) throw Error("usage: loom export RUN_DIR --vtk [--out VTK_DIR] [--overwrite]");
  if (!args.has("vtk")) throw Error("say what to export: --vtk (ParaView .vtp/.pvd files, the only format)");
  const vtk::ExportReport r = vtk::export_run_vtk(args.positional()[0], args.get("out"), args.has("overwrite"));
  out << "wrote " << r.frames << " frames of " << r.cloths << " cloth" << (r.cloths == 1 ? "" : "s") << " and "
      << r.obstacles << " obstacle" << (r.obstacles == 1 ? "" : "s") << " to " << r.vtk_dir
      << " (open cloth0.pvd in ParaView)\n";
  return 0;
}

}  // namespace loom::experiments
