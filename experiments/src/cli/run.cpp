// loom run SCENE.json --out DIR [--frames N]: simulate a scene on its fixed mesh.
#include <ostream>

#include "loom/core/errors.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/run_output.hpp"
#include "loom/experiments/sim/simulation.hpp"

namespace loom::experiments {

int cmd_run(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"out", true}, {"frames", true}, {"quiet", false}});
  if (args.positional().size() != 1 || !args.has("out"))
    throw Error("usage: loom run SCENE.json --out DIR [--frames N] [--quiet]");
  Scene scene = load_scene(args.positional()[0]);
  const long frames = args.get_int("frames", scene.end_frame);
  if (frames < 0) throw Error("--frames: expected a non-negative frame count, got " + std::to_string(frames));
  scene.end_frame = static_cast<int>(frames);

  Simulation sim(scene);
  RunOutput output(args.get("out"), scene);
  output.write_frame(sim, sim.snapshot());
  const bool quiet = args.has("quiet");
  for (int f = 1; f <= scene.end_frame; ++f) {
    FrameTelemetry t;
    try {
      t = sim.advance_frame();
    } catch (const SolverError& e) {
      output.write_failure(sim, e.what());
      err << "loom run: simulation failed: " << e.what() << "\n"
          << "loom run: last good state written to " << output.dir() << "/last_good.obj (frames up to "
          << sim.frame() << " are in " << output.dir() << "/frames)\n";
      return 1;
    }
    output.write_frame(sim, t);
    if (!quiet)
      out << "frame " << t.frame << "  t=" << t.time << " s  KE=" << t.kinetic_energy
          << " J  stretch=[" << t.min_stretch << ", " << t.max_stretch << "]  wall=" << t.wall_s << " s\n";
  }
  out << "wrote " << scene.end_frame + 1 << " frames to " << output.dir() << "\n";
  return 0;
}

}  // namespace loom::experiments
