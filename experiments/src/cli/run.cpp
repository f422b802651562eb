// loom run SCENE.json --out DIR [--frames N] [--uniform] [--quiet] [--overwrite | --resume]
// [--checkpoint-every K] [--vtk] [--threads N]: the adaptive simulation loop, checkpointed and resumable; SIGINT
// and SIGTERM stop it at the end of the current frame. --vtk adds DIR/vtk/ (export/vtk_series.hpp).
#include <sys/resource.h>

#include <chrono>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>

#include <tbb/global_control.h>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/parallel.hpp"
#include "loom/experiments/arcsim.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/experiments/export/vtk_series.hpp"
#include "loom/experiments/progress.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/stop_signals.hpp"
#include "loom/experiments/sim/collision_stage.hpp"
#include "loom/experiments/sim/remesh_stage.hpp"
#include "loom/experiments/sim/run_output.hpp"
#include "loom/experiments/sim/simulation.hpp"
#include "loom/experiments/study/run_summary.hpp"

namespace loom::experiments {

namespace {
// The process's peak resident memory (MiB) and CPU time over wall time since `start` (1 = one
// core busy throughout), for summary.json.
core::json process_usage(std::chrono::steady_clock::time_point start) {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const double cpu = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {{"peak_rss_mib", static_cast<double>(u.ru_maxrss) / 1024.0},  // ru_maxrss is in KiB on Linux
          {"cpu_utilisation", wall > 0 ? cpu / wall : 0.0},
          {"threads", core::max_threads()},  // the parallel loops' thread limit in force
          {"process_wall_s", wall}};
}
// The thread count: --threads N, else the scene's `threads` (0: every core).
int thread_count(const Args& args, const Scene& scene) {
  if (!args.has("threads")) return scene.threads;
  const long n = args.get_int("threads", 0);
  if (n < 1 || n > kMaxThreads)
    throw Error("--threads: expected a thread count in [1, " + std::to_string(kMaxThreads) + "], got " +
                std::to_string(n));
  return static_cast<int>(n);
}
// What a checkpoint must match to be resumed: the resolved scene without its end frame (a
// resumed run may go further than the first one) and the options that change results.
std::string run_context(const Scene& scene, bool uniform) {
  core::json j = scene_to_json(scene);
  j.erase("end_frame");
  j.erase("threads");  // results do not depend on the thread count: a run may resume with another
  j["uniform"] = uniform;
  return j.dump();
}

}  // namespace

int cmd_run(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  const auto started = std::chrono::steady_clock::now();
  Args args(argv, {{"out", true}, {"frames", true}, {"quiet", false}, {"uniform", false}, {"format", true},
                   {"ignore-unsupported", false}, {"arcsim-collision-stiffness", false}, {"overwrite", false},
                   {"resume", false}, {"checkpoint-every", true}, {"vtk", false}, {"threads", true}});
  if (args.positional().size() != 1 || !args.has("out"))
    throw Error("usage: loom run SCENE.json --out DIR [--frames N] [--uniform] [--quiet] [--overwrite | --resume] "
                "[--checkpoint-every K] [--vtk] [--threads N] [--format arcsim|loom] [--ignore-unsupported]");
  if (args.has("overwrite") && args.has("resume"))
    throw Error("--overwrite and --resume exclude each other: --overwrite clears DIR and starts again, --resume "
                "continues the run in DIR");
  const long checkpoint_every = args.get_int("checkpoint-every", 1);
  if (checkpoint_every < 0)
    throw Error("--checkpoint-every: expected a frame interval >= 0 (0: only when stopped by a signal), got " +
                std::to_string(checkpoint_every));
  ArcsimImport imp;
  bool arcsim = false;
  Scene scene = load_any_scene(args.positional()[0], scene_format(args), arcsim_options(args), &imp, &arcsim);
  if (arcsim) {
    print_import("loom run", imp, out, err);
    scene.import_notes = imp.notes();
  }
  const long frames = args.get_int("frames", scene.end_frame);
  if (frames < 0) throw Error("--frames: expected a non-negative frame count, got " + std::to_string(frames));
  if (frames > std::numeric_limits<int>::max())
    throw Error("--frames: " + std::to_string(frames) + " exceeds the largest frame count, " +
                std::to_string(std::numeric_limits<int>::max()));
  scene.end_frame = static_cast<int>(frames);
  const bool uniform = args.has("uniform");
  // The parallel loops' threads for the whole run (absent: oneTBB's default, every core).
  std::optional<tbb::global_control> thread_limit;
  if (const int threads = thread_count(args, scene); threads > 0)
    thread_limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

  // Everything that can refuse the scene runs before the output folder is touched.
  Simulation sim(scene);
  CollisionStage collisions(sim.scene());
  RemeshStage remeshing(sim.scene(), collisions.obstacles(), uniform);
  collisions.attach(sim);
  const std::string out_dir = args.get("out");
  const std::string checkpoint = prepare_run_dir(
      out_dir, args.has("resume") ? RunDirPolicy::resume : args.has("overwrite") ? RunDirPolicy::overwrite : RunDirPolicy::fresh);
  const std::string context = run_context(scene, uniform);
  std::optional<RunOutput> output;
  // --vtk: DIR/vtk/, written with each frame's files; sizing fields where the cloth is remeshed.
  std::optional<vtk::VtkSeries> paraview;
  auto write_vtk = [&](int frame, double t, double t_prev) {
    if (!paraview) return;
    std::vector<vtk::ClothFrame> cloths;
    for (int c = 0; c < sim.num_cloths(); ++c)
      cloths.push_back(vtk::cloth_frame(sim.mesh(c), scene.cloths[c].remesh.enabled && !uniform));
    paraview->write_frame(frame, t, cloths, vtk::obstacle_frames(collisions.obstacles(), t, t_prev, scene.frame_time));
  };
  if (checkpoint.empty()) {
    if (args.has("resume")) out << "loom run: --resume: no checkpoint in " << out_dir << "; starting at frame 0\n";
    output.emplace(out_dir, scene);
  }
  const bool quiet = args.has("quiet");
  ProgressReporter progress(out, scene.end_frame, "loom run", quiet ? ProgressMode::Plain : ProgressMode::Auto);
  // Every failure from here on (the solver, remeshing, separation, a non-finite value, output)
  // ends the run with DIR/error.txt, DIR/last_good.obj and a summary.json that says it failed.
  auto fail = [&](const std::string& what, const std::exception& e) {
    if (!quiet) progress.finish();
    const std::string message = what + ": " + e.what();
    if (!output) {  // resuming, before the folder was taken over: leave it as it was
      err << "loom run: " << message << "\n";
      return 1;
    }
    try {
      output->write_failure(sim, message);
      write_run_summary(output->dir(), message, process_usage(started));
    } catch (const std::exception& again) {
      err << "loom run: could not write the failure files: " << again.what() << "\n";
    }
    err << "loom run: " << message << "\n"
        << "loom run: last good state written to " << output->dir() << "/last_good.obj (frames up to "
        << sim.frame() << " are in " << output->dir() << "/frames)\n";
    return 1;
  };
  StopSignals stop_signals(/*second_kills=*/true);  // the first SIGINT/SIGTERM ends the run after its frame
  try {
    remeshing.initialise(sim);
  } catch (const std::exception& e) {
    return fail("start-up remeshing failed", e);
  }
  if (!checkpoint.empty()) {
    try {
      std::istringstream in(core::read_text_file(checkpoint));  // binary-safe on POSIX
      sim.read_checkpoint(in, context, checkpoint);
    } catch (const std::exception& e) {
      return fail("cannot resume", e);  // the message names the checkpoint file
    }
    if (sim.frame() > scene.end_frame)
      throw Error("--resume: the checkpoint in " + out_dir + " is at frame " + std::to_string(sim.frame()) +
                  ", beyond the last frame asked for (" + std::to_string(scene.end_frame) + "); give --frames " +
                  std::to_string(sim.frame()) + " or more");
    output.emplace(out_dir, scene, sim.frame());
    // The ParaView collections then list the frames up to the checkpoint, with or without --vtk now.
    if (args.has("vtk") || vtk::has_series(out_dir)) {
      paraview.emplace(out_dir + "/vtk", sim.num_cloths(), collisions.obstacles().size());
      paraview->restore(vtk::read_frame_times(out_dir), sim.frame());
      if (!args.has("vtk")) paraview.reset();
    }
    out << "loom run: resuming " << out_dir << " from frame " << sim.frame() << " (time " << num(sim.time())
        << " s)\n";
  }
  sim.set_frame_hook([&](Simulation& s, int) {
    using Clock = std::chrono::steady_clock;
    remeshing.frame(s, s.time());
    auto t0 = Clock::now();
    collisions.count_penetrations(s, s.time());
    s.add_hook_seconds("collisions", std::chrono::duration<double>(Clock::now() - t0).count());
    t0 = Clock::now();
    remeshing.measure(s);
    s.add_hook_seconds("measurement", std::chrono::duration<double>(Clock::now() - t0).count());
  });
  if (checkpoint.empty()) {
    try {
      if (args.has("vtk")) paraview.emplace(out_dir + "/vtk", sim.num_cloths(), collisions.obstacles().size());
      FrameTelemetry first = sim.snapshot();
      collisions.count_penetrations(sim, 0.0);
      first.extra = sim.telemetry_extra();
      output->write_frame(sim, first);
      collisions.obstacles().write_frame(output->dir(), 0, 0.0);
      write_vtk(0, 0.0, 0.0);
      if (checkpoint_every > 0) output->write_checkpoint(sim, context);
    } catch (const std::exception& e) {
      return fail("writing frame 0 failed", e);
    }
  }

  for (int f = sim.frame() + 1; f <= scene.end_frame; ++f) {
    FrameTelemetry t;
    const double previous_time = sim.time();
    try {
      t = sim.advance_frame();
    } catch (const std::exception& e) {
      return fail("simulation failed", e);
    }
    const bool stopping = StopSignals::requested() != 0;
    try {
      // Output: the frame's cloth and obstacle files, timed into the frame's telemetry (and its
      // wall time), then the checkpoint, so that a checkpoint never runs ahead of the frames.
      const auto t_out = std::chrono::steady_clock::now();
      output->write_meshes(sim, t.frame);
      collisions.obstacles().write_frame(output->dir(), t.frame, t.time);
      write_vtk(t.frame, t.time, previous_time);
      const double out_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_out).count();
      t.phases.emplace_back("output", out_s);
      t.wall_s += out_s;
      output->write_telemetry(t);
      if (stopping || (checkpoint_every > 0 && (t.frame % checkpoint_every == 0 || t.frame == scene.end_frame)))
        output->write_checkpoint(sim, context);
    } catch (const std::exception& e) {
      return fail("writing frame " + std::to_string(t.frame) + " failed", e);
    }
    if (!quiet) progress.update(f);
    if (stopping) {
      if (!quiet) progress.finish();
      const int sig = StopSignals::requested();
      write_run_summary(output->dir(), "", process_usage(started), /*interrupted=*/true);
      err << "loom run: stopped by " << StopSignals::name(sig) << " after frame " << t.frame
          << " of " << scene.end_frame << "; summary.json says \"completed\": false; continue with: loom run "
          << args.positional()[0] << " --out " << output->dir() << " --resume\n";
      return 128 + sig;
    }
  }
  if (!quiet) progress.finish();
  core::json summary = write_run_summary(output->dir(), "", process_usage(started));
  out << "wrote " << scene.end_frame + 1 << " frames to " << output->dir() << " (vertices mean "
      << summary["vertices_mean"].get<double>() << ", " << summary["s_per_frame_median"].get<double>()
      << " s per frame median, penetrations " << summary["penetrations_total"].get<double>() << ")\n";
  return 0;
}

}  // namespace loom::experiments
