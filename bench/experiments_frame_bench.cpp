// Google Benchmark: whole frames of a run, as `loom run` advances them (time steps with proximity
// repulsion, CCD and impact zones, remeshing, penetration counting and the quality measurement),
// at about 5k, 20k and 80k faces (the remesher's regular meshes for the three constant sizes
// have 4,096, 16,384 and 65,536), and the growth exponent of the wall time per frame against
// the face count, log(t2/t1) / log(f2/f1) (1 = linear), printed after the table.
//
// The scene is sheet_on_sphere's: a 1 m sheet dropped onto a sphere of radius 0.5 m, started 2 cm
// above it so that every timed frame is in contact, with a constant size field
// (size_min = size_max = h) so that the face count is set by h while the remesher still runs on
// every frame. The face counts are the timed frames' mean (counter `faces`). Each iteration is
// one frame; the set-up (start-up remeshing and the frames until the sheet touches) is untimed.
// Wall time (UseRealTime): the frame's loops run on every core.
//
//   build/bin/experiments_frame_bench                       (all sizes)
//   build/bin/experiments_frame_bench --benchmark_filter=/36  (one size: h = 0.036 m)
#include <benchmark/benchmark.h>

#include "bench_main.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/collision_stage.hpp"
#include "loom/experiments/sim/remesh_stage.hpp"
#include "loom/experiments/sim/simulation.hpp"

using namespace loom;

namespace {

#ifndef LOOM_SOURCE_DIR
#error "LOOM_SOURCE_DIR must name the source tree (the scene's sphere mesh is read from it)"
#endif

// Frames run before timing: the sheet falls the 2 cm onto the sphere.
constexpr int kSettleFrames = 2;

core::json frame_scene(double h) {
  core::json sizing = {{"size_min", h}, {"size_max", h}};
  core::json cloth = {{"sheet", {{"width", 1.0}, {"height", 1.0}, {"nx", 1}, {"ny", 1}}},
                      {"transform", {{"translate", {-0.5, -0.5, 0.52}}}},
                      {"material", {{"density", 0.15}}},
                      {"remesh", {{"sizing", sizing}}}};
  return {{"cloths", {cloth}},
          {"obstacles", {{{"mesh", "meshes/sphere.obj"}}}},
          {"gravity", {0, 0, -9.8}},
          {"frame_time", 0.04},
          {"frame_steps", 8},
          {"end_frame", 1000}};
}

// A run of the scene, wired as `loom run` wires it (experiments/src/cli/run.cpp).
struct FrameRun {
  std::unique_ptr<experiments::Simulation> sim;
  std::unique_ptr<experiments::CollisionStage> collisions;
  std::unique_ptr<experiments::RemeshStage> remeshing;
  explicit FrameRun(double h) {
    const std::string dir = std::string(LOOM_SOURCE_DIR) + "/experiments/scenes";
    sim = std::make_unique<experiments::Simulation>(experiments::scene_from_json(frame_scene(h), "", dir));
    collisions = std::make_unique<experiments::CollisionStage>(sim->scene());
    remeshing = std::make_unique<experiments::RemeshStage>(sim->scene(), collisions->obstacles(), false);
    collisions->attach(*sim);
    remeshing->initialise(*sim);
    sim->set_frame_hook([this](experiments::Simulation& s, int) {
      remeshing->frame(s, s.time());
      collisions->count_penetrations(s, s.time());
      remeshing->measure(s);
    });
  }
};

// Arg: h in millimetres.
void BM_Frame(benchmark::State& state) {
  const double h = static_cast<double>(state.range(0)) / 1000.0;
  FrameRun run(h);
  for (int f = 0; f < kSettleFrames; ++f) run.sim->advance_frame();
  double faces = 0;
  long frames = 0;
  std::vector<std::pair<std::string, double>> phases;  // seconds per phase, summed over frames
  for (auto _ : state) {
    const experiments::FrameTelemetry t = run.sim->advance_frame();
    faces += t.faces;
    ++frames;
    std::vector<std::pair<std::string, double>> parts = t.phases;
    // the collision stage's own split (proximity, impact detection, penetration counting, ...)
    if (t.extra.contains("collision_seconds"))
      for (const auto& [name, v] : t.extra["collision_seconds"].items())
        if (v.is_number()) parts.emplace_back("c." + name, v.get<double>());
    if (phases.empty()) phases = parts;
    else
      for (std::size_t k = 0; k < phases.size() && k < parts.size(); ++k) phases[k].second += parts[k].second;
  }
  state.counters["faces"] = faces / static_cast<double>(frames);
  // Each phase's mean seconds per frame (the phases of FrameTelemetry: assembly, linear_solve,
  // remeshing, collisions, ...), so that the exponent can be read per phase.
  for (const auto& [name, seconds] : phases)
    if (seconds > 0) state.counters[name] = seconds / static_cast<double>(frames);
}
// h = 36, 18 and 9 mm: 4,096, 16,384 and 65,536 faces.
BENCHMARK(BM_Frame)->Arg(36)->Arg(18)->Arg(9)->Iterations(3)->UseRealTime()->Unit(benchmark::kMillisecond);

// Console output plus the growth exponent of the frame time between consecutive sizes and from
// the first to the last, and of each phase from the first size to the last.
class GrowthReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      auto f = r.counters.find("faces");
      if (f == r.counters.end()) continue;
      Point p{f->second.value, r.GetAdjustedRealTime(), {}};
      for (const auto& [name, c] : r.counters)
        if (name != "faces") p.phases[name] = c.value;
      points_.push_back(std::move(p));
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (points_.size() < 2) return;
    auto exponent = [](double f1, double t1, double f2, double t2) { return std::log(t2 / t1) / std::log(f2 / f1); };
    std::printf("\ngrowth exponent of the wall time per frame, log(t2/t1)/log(f2/f1) (1 = linear):\n");
    auto print = [&](const Point& a, const Point& b) {
      std::printf("  %7.0f -> %7.0f faces: %.3f\n", a.faces, b.faces, exponent(a.faces, a.seconds, b.faces, b.seconds));
    };
    for (std::size_t k = 1; k < points_.size(); ++k) print(points_[k - 1], points_[k]);
    const Point &first = points_.front(), &last = points_.back();
    if (points_.size() > 2) print(first, last);
    std::printf("per phase, %.0f -> %.0f faces (seconds per frame):\n", first.faces, last.faces);
    for (const auto& [name, t1] : first.phases) {
      auto it = last.phases.find(name);
      if (it == last.phases.end() || !(t1 > 0) || !(it->second > 0)) continue;
      std::printf("  %-14s %9.4f -> %9.4f s: %.3f\n", name.c_str(), t1, it->second,
                  exponent(first.faces, t1, last.faces, it->second));
    }
  }

 private:
  struct Point {
    double faces, seconds;                 // mean faces, wall seconds per frame
    std::map<std::string, double> phases;  // seconds per frame of each phase
  };
  std::vector<Point> points_;  // in run order
};
}  // namespace

int main(int argc, char** argv) { return run_benchmarks<GrowthReporter>(argc, argv); }
