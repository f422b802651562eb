// The simulation loop: handles, implicit steps, the per-frame hook, telemetry (CGAL-free).
#include "loom/experiments/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/export.hpp"
#include "loom/experiments/sim/motion.hpp"
#include "loom/physics/materials/data_material.hpp"
#include "loom/physics/strain_limiting.hpp"

namespace loom::experiments {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Phase names, in the order telemetry lists them.
const char* const kPhases[] = {"assembly", "linear_solve", "strain_limiting", "remeshing", "collisions", "separation", "measurement"};
constexpr int kNumPhases = 7;
}  // namespace

core::json FrameTelemetry::to_json() const {
  core::json j;
  j["frame"] = frame;
  j["time"] = time;
  j["vertices"] = vertices;
  j["faces"] = faces;
  j["wall_s"] = wall_s;
  core::json ph = core::json::object();
  for (const auto& [name, s] : phases) ph[name] = s;
  j["phases"] = ph;
  j["kinetic_energy"] = kinetic_energy;
  j["elastic_energy"] = elastic_energy;
  j["steps"] = steps;
  j["solver_iterations"] = {{"linear", linear_iterations},
                            {"strain_limit_outer", constraint_outer_iterations},
                            {"strain_limit_inner", constraint_inner_iterations},
                            {"contact", contact_iterations}};
  j["min_stretch"] = min_stretch;
  j["max_stretch"] = max_stretch;
  j["max_stretch_p99"] = max_stretch_p99;
  j["dt_halvings"] = dt_halvings;
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

Simulation::Simulation(Scene scene) : scene_(std::move(scene)) {
  for (std::size_t c = 0; c < scene_.cloths.size(); ++c) {
    // a data-driven material's table (ARCSIM_FORMAT.md §8), relative to the scene's folder
    physics::load_material_data(scene_.cloths[c].material, scene_.dir,
                                "cloths[" + std::to_string(c) + "].material.data");
    Cloth cl;
    cl.mesh = build_cloth(scene_.cloths[c], "cloths[" + std::to_string(c) + "]");
    cloths_.push_back(std::move(cl));
  }
  for (std::size_t h = 0; h < scene_.handles.size(); ++h) {
    const HandleSpec& spec = scene_.handles[h];
    ResolvedHandle rh;
    rh.cloth = spec.cloth;
    rh.soft = spec.soft;
    rh.motion = spec.motion;
    rh.start_time = spec.start_time;
    rh.end_time = spec.end_time;
    rh.fade_time = spec.fade_time;
    rh.motion_relative = spec.motion_relative;
    rh.mesh_vertices = select_handle_vertices(*cloths_[spec.cloth].mesh, spec, "handles[" + std::to_string(h) + "]");
    // Every handle vertex, soft ones too, is preserved by remeshing from the start; hard ones are
    // pinned once the handle is active.
    for (int v : rh.mesh_vertices) set_handle_vertex(*cloths_[spec.cloth].mesh, v, false, true);
    handles_.push_back(std::move(rh));
  }
  for (int c = 0; c < num_cloths(); ++c) {
    resync_from_mesh(c);
    cloths_[c].integrator = std::make_unique<physics::Integrator>(scene_.integrator, scene_.solver);
  }
  for (auto& h : handles_)
    for (int v : h.mesh_vertices) h.rest_u.push_back(material_point_of(*cloths_[h.cloth].mesh, v));
  activate_handles(0.0);  // handles with start_time 0 hold from the initial state
}

void Simulation::activate_handles(double t_next) {
  for (auto& h : handles_) {
    if (h.active || h.released || t_next < h.start_time) continue;
    h.active = true;
    Cloth& cl = cloths_[h.cloth];
    const Pose at = motion_pose(h.motion, t_next);
    h.rest_positions.clear();
    for (int v : h.mesh_vertices) {
      const int dense = cl.arrays.index.to_dense[v];
      const Eigen::Vector3d x = cl.state.x.row(dense).transpose();
      h.rest_positions.push_back(h.motion_relative ? at.apply_inverse(x) : x);
      if (!h.soft) {
        set_handle_vertex(*cl.mesh, v, true, true);
        cl.state.pinned[dense] = 1;
      }
    }
  }
}

Simulation::~Simulation() = default;

void Simulation::resync_from_mesh(int c) {
  Cloth& cl = cloths_[c];
  cl.arrays = core::export_arrays(*cl.mesh);
  physics::State fresh = physics::build_state(cl.arrays, scene_.cloths[c].material);
  // The sparsity pattern's key changes only with the triangles or hinges: a remesh that changed
  // nothing, or only moved vertices, keeps the system matrix's pattern, its CHOLMOD analysis and
  // the collision hierarchies built for the last one (the arrays are exported in the mesh's
  // order, so an unchanged mesh gives the same indices). Otherwise the new key is never equal to
  // a pattern built before. The rest data are rebuilt either way (u may have moved), and
  // rebuild_version keys what depends on u or x (State).
  const physics::State& old = cl.state;
  const bool same = fresh.num_vertices() == old.num_vertices() && fresh.faces.rows() == old.faces.rows() &&
                    fresh.hinges.rows() == old.hinges.rows() && fresh.faces == old.faces && fresh.hinges == old.hinges;
  fresh.topology_version = same ? old.topology_version : old.topology_version + 1;
  fresh.rebuild_version = old.rebuild_version + 1;
  cl.state = std::move(fresh);
  remap_handles(c);
}

void Simulation::remap_handles(int c) {
  const std::map<std::pair<double, double>, int> by_u = vertices_by_material_point(*cloths_[c].mesh);
  for (auto& h : handles_) {
    if (h.cloth != c || h.rest_u.empty() || h.released) continue;  // rest_u is empty while constructing
    for (std::size_t k = 0; k < h.rest_u.size(); ++k) {
      auto it = by_u.find({h.rest_u[k].x(), h.rest_u[k].y()});
      if (it == by_u.end())
        throw SolverError("handle vertex at u (" + num(h.rest_u[k].x()) + ", " +
                          num(h.rest_u[k].y()) + ") of cloth " + std::to_string(c) +
                          " no longer exists after remeshing");
      h.mesh_vertices[k] = it->second;
    }
  }
}

std::vector<Eigen::Vector2d> Simulation::held_material_points(int c) const {
  std::vector<Eigen::Vector2d> out;
  for (const auto& h : handles_)
    if (h.cloth == c && !h.released) out.insert(out.end(), h.rest_u.begin(), h.rest_u.end());
  return out;
}

void Simulation::release_handles(double dt) {
  for (auto& h : handles_) {
    if (h.released || time_ < h.end_time + h.fade_time - 0.5 * dt) continue;
    h.released = true;
    Cloth& cl = cloths_[h.cloth];
    for (int v : h.mesh_vertices) {
      set_handle_vertex(*cl.mesh, v, false, false);
      cl.state.pinned[cl.arrays.index.to_dense[v]] = 0;
    }
  }
}

void Simulation::sync_meshes() {
  for (auto& cl : cloths_) {
    physics::copy_to_arrays(cl.state, cl.arrays);
    core::import_arrays(*cl.mesh, cl.arrays);
  }
}

physics::StepInputs Simulation::step_inputs(int c, double t_next, double dt) const {
  const Cloth& cl = cloths_[c];
  physics::StepInputs in;
  in.dt = dt;
  in.step_index = steps_;
  in.forces.gravity = scene_.gravity;
  in.forces.wind.velocity = scene_.wind.velocity;
  in.forces.wind.density = scene_.wind.density;
  in.forces.wind.drag = scene_.wind.drag;
  in.forces.handle_stiffness = scene_.integrator.handle_stiffness;
  std::vector<Eigen::Vector3d> soft_targets, pin_targets;
  for (const auto& h : handles_) {
    if (h.cloth != c || h.released || !h.active) continue;
    const Pose pose = motion_pose(h.motion, t_next);
    // Strength: 1 up to end_time, then the fade of ARCSIM_FORMAT.md §5.1 (soft handles only).
    double w = 1.0;
    if (t_next > h.end_time) w = std::pow(std::max(0.0, 1.0 - (t_next - h.end_time) / (h.fade_time + handle_fade_epsilon)), 4);
    for (std::size_t k = 0; k < h.mesh_vertices.size(); ++k) {
      const int dense = cl.arrays.index.to_dense[h.mesh_vertices[k]];
      const Eigen::Vector3d target = pose.apply(h.rest_positions[k]);
      if (h.soft) {
        in.forces.handle_vertices.push_back(dense);
        in.forces.handle_weights.push_back(w);
        soft_targets.push_back(target);
      } else {
        in.pin_vertices.push_back(dense);
        pin_targets.push_back(target);
      }
    }
  }
  in.forces.handle_targets.resize(static_cast<int>(soft_targets.size()), 3);
  for (std::size_t k = 0; k < soft_targets.size(); ++k) in.forces.handle_targets.row(k) = soft_targets[k].transpose();
  in.pin_targets.resize(static_cast<int>(pin_targets.size()), 3);
  for (std::size_t k = 0; k < pin_targets.size(); ++k) in.pin_targets.row(k) = pin_targets[k].transpose();
  return in;
}

void Simulation::step_all(double dt, int halvings_left, FrameTelemetry& tel, double* phase) {
  release_handles(dt);
  activate_handles(time_ + dt);
  std::vector<physics::State> saved;
  for (const auto& cl : cloths_) saved.push_back(cl.state);
  const double t_next = time_ + dt;
  try {
    for (int c = 0; c < num_cloths(); ++c) {
      Cloth& cl = cloths_[c];
      physics::StepReport r;
      try {
        physics::StepInputs in = step_inputs(c, t_next, dt);
        if (pre_step_hook_) {
          const auto t_hook = Clock::now();
          pre_step_hook_(*this, c, time_, dt, in);
          phase[4] += seconds_since(t_hook);
        }
        r = cl.integrator->step(cl.state, in);
        if (step_hook_) {
          const auto t_hook = Clock::now();
          step_hook_(*this, c, time_, dt);
          phase[4] += seconds_since(t_hook);
        }
      } catch (const std::exception& e) {
        // Any failure of the step (the solver, collisions, a non-finite value anywhere) fails it:
        // it is retried with half the time step, then the frame fails with the last good state.
        const std::string what = e.what();
        const std::string step = what.rfind("step ", 0) == 0 ? std::string() : "step " + std::to_string(steps_) + ": ";
        throw SolverError("frame " + std::to_string(frame_ + 1) +
                          (num_cloths() > 1 ? ", cloth " + std::to_string(c) : std::string()) + ", " + step + what);
      }
      phase[0] += r.seconds_assembly;
      phase[1] += r.seconds_solve;
      phase[2] += r.seconds_strain_limits;
      tel.linear_iterations += r.linear_iterations;
      tel.constraint_outer_iterations += r.strain_limits.outer_iterations;
      tel.constraint_inner_iterations += r.strain_limits.inner_iterations;
      tel.contact_iterations += r.contact_iterations;
    }
  } catch (const SolverError&) {
    for (int c = 0; c < num_cloths(); ++c) cloths_[c].state = saved[c];  // the last good state
    if (halvings_left <= 0) throw;
    ++tel.dt_halvings;
    step_all(dt / 2, halvings_left - 1, tel, phase);
    step_all(dt / 2, halvings_left - 1, tel, phase);
    return;
  }
  time_ = t_next;
  ++steps_;
}

void Simulation::add_hook_seconds(const std::string& phase, double s) {
  if (phase == "separation") hook_split_[0] += s;
  else if (phase == "collisions") hook_split_[1] += s;
  else if (phase == "measurement") hook_split_[2] += s;
  else throw Error("add_hook_seconds: unknown phase '" + phase + "' (separation, collisions, measurement)");
}

FrameTelemetry Simulation::advance_frame() {
  const auto t_frame = Clock::now();
  double phase[kNumPhases] = {0, 0, 0, 0, 0, 0, 0};
  FrameTelemetry tel;
  extra_ = core::json::object();
  for (double& h : hook_split_) h = 0;
  const double dt = scene_.frame_time / scene_.frame_steps;
  for (int s = 0; s < scene_.frame_steps; ++s) step_all(dt, scene_.collision.dt_halvings, tel, phase);
  ++frame_;
  const auto t_hook = Clock::now();
  if (hook_) {
    // Remeshing, separation and measurement: any failure there (loom::Error, or a standard
    // exception such as bad_alloc) ends the frame with the states of the last good step.
    std::vector<physics::State> saved;
    for (const auto& cl : cloths_) saved.push_back(cl.state);
    try {
      hook_(*this, frame_);
    } catch (const std::exception& e) {
      for (int c = 0; c < num_cloths(); ++c) cloths_[c].state = saved[c];
      throw SolverError("frame " + std::to_string(frame_) + " (after step " + std::to_string(steps_) + "): " + e.what());
    }
  }
  const double hook_s = seconds_since(t_hook);
  phase[4] += hook_split_[1];
  phase[5] = hook_split_[0];
  phase[6] = hook_split_[2];
  phase[3] = std::max(hook_s - hook_split_[0] - hook_split_[1] - hook_split_[2], 0.0);
  sync_meshes();
  FrameTelemetry snap = snapshot();
  snap.linear_iterations = tel.linear_iterations;
  snap.constraint_outer_iterations = tel.constraint_outer_iterations;
  snap.constraint_inner_iterations = tel.constraint_inner_iterations;
  snap.contact_iterations = tel.contact_iterations;
  snap.dt_halvings = tel.dt_halvings;
  snap.phases.clear();
  for (int k = 0; k < kNumPhases; ++k) snap.phases.emplace_back(kPhases[k], phase[k]);
  snap.extra = extra_;
  snap.wall_s = seconds_since(t_frame);
  return snap;
}

FrameTelemetry Simulation::snapshot() const {
  FrameTelemetry t;
  t.frame = frame_;
  t.time = time_;
  t.steps = steps_;
  t.min_stretch = INFINITY, t.max_stretch = -INFINITY;
  std::vector<double> largest;
  for (const auto& cl : cloths_) {
    t.vertices += cl.state.num_vertices();
    t.faces += cl.state.num_faces();
    t.kinetic_energy += physics::kinetic_energy(cl.state);
    physics::AssemblyOptions opt;
    opt.terms = physics::EnergyTerms{true, true, false, false, false};
    physics::AssemblyResult res;
    physics::assemble(cl.state, {}, opt, nullptr, res);
    t.elastic_energy += res.elastic_energy();
    const Eigen::Vector2d r = physics::principal_stretch_range(cl.state);
    t.min_stretch = std::min(t.min_stretch, r[0]);
    t.max_stretch = std::max(t.max_stretch, r[1]);
    const std::vector<double> l = physics::largest_principal_stretches(cl.state);
    largest.insert(largest.end(), l.begin(), l.end());
  }
  if (!largest.empty()) {  // the nearest-rank 99th percentile
    const std::size_t k = std::min(largest.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * largest.size())) - 1);
    std::nth_element(largest.begin(), largest.begin() + k, largest.end());
    t.max_stretch_p99 = largest[k];
  }
  for (const char* p : kPhases) t.phases.emplace_back(p, 0.0);
  return t;
}

}  // namespace loom::experiments
