#pragma once
// The simulation loop (ARCHITECTURE.md, data flow of one frame): scene -> cloth meshes ->
// physics arrays; every step: handles to their scripted targets, one implicit step per cloth;
// every frame: the frame hook (where remeshing and separation slot in), then the meshes are
// synchronised and the frame's telemetry is returned. CGAL-free header.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "loom/core/mesh_arrays.hpp"
#include "loom/core/params_io.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/scene_mesh.hpp"
#include "loom/physics/integrator.hpp"
#include "loom/physics/state.hpp"

namespace loom::experiments {

// One line of telemetry.jsonl.
struct FrameTelemetry {
  int frame = 0;
  double time = 0;           // s
  int vertices = 0, faces = 0;
  double wall_s = 0;         // wall-clock seconds of the frame
  std::vector<std::pair<std::string, double>> phases;  // seconds per phase, in a fixed order
  double kinetic_energy = 0;   // J
  double elastic_energy = 0;   // J (stretching + bending at the frame's positions)
  long steps = 0;              // time steps taken so far
  int linear_iterations = 0;   // CG iterations this frame (0 with the direct solver)
  int constraint_outer_iterations = 0, constraint_inner_iterations = 0;  // strain limiting
  int contact_iterations = 0;  // chord iterations on the contact terms, summed over the frame's steps
  double min_stretch = 1, max_stretch = 1;  // principal stretches over all faces
  double max_stretch_p99 = 1;  // 99th percentile over faces of each face's largest principal stretch
  int dt_halvings = 0;                      // steps retried with a smaller time step
  core::json extra = core::json::object();  // keys added by the stages (collisions, remeshing)
  core::json to_json() const;
};

// A handle resolved against its cloth: mesh vertex indices and their initial world positions.
struct ResolvedHandle {
  int cloth = 0;
  bool soft = false;
  Motion motion;
  double start_time = 0;  // s, HandleSpec::start_time
  double end_time = 0;    // s, HandleSpec::end_time
  double fade_time = 0;   // s, HandleSpec::fade_time
  bool motion_relative = false;
  bool active = false;    // captured (from the first step ending at or after start_time)
  bool released = false;  // past end_time (+ fade_time): its vertices are free and no longer tracked
  std::vector<int> mesh_vertices;
  // Positions the motion carries: the vertices' world positions at activation (mapped through
  // the inverse of the activation pose when motion_relative).
  std::vector<Eigen::Vector3d> rest_positions;
  // Material coordinates of the handle's vertices: pinned vertices survive remeshing with their
  // u unchanged, so the handle finds them again after every topology change.
  std::vector<Eigen::Vector2d> rest_u;
};

class Simulation {
 public:
  // Builds every cloth (throws ConfigError/MeshError/ParseError with key paths).
  explicit Simulation(Scene scene);
  ~Simulation();

  // Called once per frame after the physics steps; remeshing and separation go here. A hook
  // that changes a mesh's topology must call resync_from_mesh for that cloth.
  using FrameHook = std::function<void(Simulation&, int frame)>;
  void set_frame_hook(FrameHook hook) { hook_ = std::move(hook); }
  // Called after cloth c's implicit step from time t over dt (collision response goes here); it
  // may move state(c).x and .v. Throwing SolverError fails the step: the step is retried with
  // half the time step (collision.dt_halvings times at most) before the frame fails.
  using StepHook = std::function<void(Simulation&, int cloth, double t, double dt)>;
  void set_step_hook(StepHook hook) { step_hook_ = std::move(hook); }
  // Called before cloth c's implicit step from time t over dt, with the step's inputs to
  // complete (proximity repulsion pairs go here). Throwing SolverError fails the step as above.
  using PreStepHook = std::function<void(Simulation&, int cloth, double t, double dt, physics::StepInputs&)>;
  void set_pre_step_hook(PreStepHook hook) { pre_step_hook_ = std::move(hook); }
  // Telemetry keys for the current frame, added by hooks; merged into the frame's telemetry.
  core::json& telemetry_extra() { return extra_; }
  // Seconds of the frame hook that belong to another phase than `remeshing` (the hook's total):
  // "separation" (after remeshing), "collisions" (penetration counting), "measurement"
  // (quality and the invariant checker). Throws loom::Error for any other name.
  void add_hook_seconds(const std::string& phase, double s);

  // Runs frame_steps time steps, the hook, and synchronises the meshes. Throws SolverError
  // ("frame F, step N: ..."); the states then hold the last good step.
  FrameTelemetry advance_frame();
  // Telemetry of the current state without stepping (frame 0).
  FrameTelemetry snapshot() const;

  // Checkpoints (`loom run --resume`, sim/checkpoint.cpp): everything a later frame reads,
  // exactly: every mesh as a core mesh image (connectivity in index order and all attributes),
  // the frame, time and step counters, the handles' state and the integrators' warm starts;
  // the physics states are rebuilt from the meshes on reading, as after a remesh. `context`
  // identifies the run (scene and options); read_checkpoint refuses a checkpoint written with
  // another context. Call at a frame boundary, on a simulation built from the same scene and
  // start-up remeshed. Throws loom::ParseError naming `source` for a damaged file.
  void write_checkpoint(std::ostream& out, const std::string& context);
  void read_checkpoint(std::istream& in, const std::string& context, const std::string& source);

  // Writes x, x0, v of every state back onto its mesh.
  void sync_meshes();
  // Re-exports cloth c's arrays from its mesh and rebuilds its state (after a topology change).
  // State::topology_version is kept when the triangles and hinges are unchanged, else bumped.
  void resync_from_mesh(int c);

  const Scene& scene() const { return scene_; }
  int frame() const { return frame_; }
  double time() const { return time_; }
  long steps() const { return steps_; }
  int num_cloths() const { return static_cast<int>(cloths_.size()); }
  core::ClothMesh& mesh(int c) { return *cloths_[c].mesh; }
  const core::ClothMesh& mesh(int c) const { return *cloths_[c].mesh; }
  physics::State& state(int c) { return cloths_[c].state; }
  const physics::State& state(int c) const { return cloths_[c].state; }
  const std::vector<ResolvedHandle>& handles() const { return handles_; }
  // Material points of the vertices that the active (not yet released) handles of cloth c hold:
  // remeshing must keep a vertex at each (the invariant checker's pinned_vertex_missing).
  std::vector<Eigen::Vector2d> held_material_points(int c) const;

 private:
  struct Cloth {
    ClothMeshPtr mesh;
    core::MeshArrays arrays;
    physics::State state;
    std::unique_ptr<physics::Integrator> integrator;
  };
  physics::StepInputs step_inputs(int c, double t_next, double dt) const;
  // One step of every cloth from time_ over dt, retried as two half steps on failure.
  void step_all(double dt, int halvings_left, FrameTelemetry& tel, double* phase);
  void remap_handles(int c);
  // Releases every handle whose end_time has come by the start of a step of length dt.
  void release_handles(double dt);
  void activate_handles(double t_next);

  Scene scene_;
  std::vector<Cloth> cloths_;
  std::vector<ResolvedHandle> handles_;
  FrameHook hook_;
  StepHook step_hook_;
  PreStepHook pre_step_hook_;
  core::json extra_ = core::json::object();
  double hook_split_[3] = {0, 0, 0};  // separation, collisions, measurement within the hook
  int frame_ = 0;
  double time_ = 0;
  long steps_ = 0;
};

}  // namespace loom::experiments
