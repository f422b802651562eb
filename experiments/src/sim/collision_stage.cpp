#include "loom/experiments/sim/collision_stage.hpp"

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/obstacle_proximity.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"
#include "loom/physics/response/impact_zones.hpp"
#include "loom/physics/response/repulsion.hpp"

namespace loom::experiments {

namespace col = physics::collision;

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
// Adds s seconds to telemetry extra["collision_seconds"][key] (the collisions phase, split).
void add_seconds(core::json& extra, const char* key, double s) {
  core::json& split = extra["collision_seconds"];
  if (!split.is_object()) split = core::json::object();
  split[key] = split.value(key, 0.0) + s;
}
}  // namespace

CollisionStage::CollisionStage(const Scene& scene)
    : obstacles_(scene), params_(scene.collision), solver_(scene.solver) {
  for (int k = 0; k < obstacles_.size(); ++k) {
    const int n = static_cast<int>(obstacles_.positions(k, 0.0).rows());
    obstacle_meshes_.push_back(std::make_unique<col::SweptMesh>(Eigen::MatrixXi(obstacles_.triangles(k)), n));
    obstacle_surfaces_.push_back(std::make_unique<col::ObstacleSurface>(obstacles_.triangles(k), n));
  }
}

CollisionStage::~CollisionStage() = default;

col::SweptMesh& CollisionStage::cloth_mesh(const physics::State& s, int c) {
  if (static_cast<int>(cloth_meshes_.size()) <= c) cloth_meshes_.resize(c + 1);
  CachedMesh& m = cloth_meshes_[c];
  if (!m.mesh || m.topology_version != s.topology_version) {
    m.mesh = std::make_unique<col::SweptMesh>(Eigen::MatrixXi(s.faces), s.num_vertices());
    m.topology_version = s.topology_version;
  }
  return *m.mesh;
}

void CollisionStage::attach(Simulation& sim) {
  sim.set_step_hook([this](Simulation& s, int c, double t, double dt) { step(s, c, t, dt); });
  sim.set_pre_step_hook([this](Simulation& s, int c, double t, double dt, physics::StepInputs& in) {
    add_repulsion(s, c, t, dt, in);
  });
}

void CollisionStage::add_repulsion(Simulation& sim, int c, double t, double dt, physics::StepInputs& in) {
  if (!params_.enabled) return;
  const physics::State& s = sim.state(c);
  const double distance = col::proximity_distance(params_);
  const Eigen::MatrixXd x = s.x;
  col::SweptMesh& cm = cloth_mesh(s, c);
  auto& pairs = in.forces.repulsion_pairs;
  int obstacle_pairs = 0;
  auto t0 = Clock::now();
  for (int k = 0; k < obstacles_.size(); ++k) {
    // Predictive (obstacle_proximity.hpp): the cloth now against the obstacle at the step's end.
    const core::MatX3 start = obstacles_.positions(k, t);
    const core::MatX3 end = obstacles_.moving(k) ? obstacles_.positions(k, t + dt) : start;
    const core::MatX3 ov = obstacles_.moving(k) ? core::MatX3((end - start) / dt) : core::MatX3::Zero(start.rows(), 3);
    const double displacement = start.rows() > 0 ? (end - start).rowwise().norm().maxCoeff() : 0.0;
    obstacle_surfaces_[k]->update(end);
    const col::ProximityBetween prox =
        col::obstacle_proximity(cm, x, *obstacle_meshes_[k], *obstacle_surfaces_[k], Eigen::MatrixXd(end), distance + displacement);
    const auto found = physics::response::cloth_obstacle_pairs(prox, end, ov, params_.friction_obstacle);
    pairs.insert(pairs.end(), found.begin(), found.end());
    obstacle_pairs += static_cast<int>(found.size());
  }
  core::json& extra = sim.telemetry_extra();
  add_seconds(extra, "proximity_obstacle", seconds_since(t0));
  t0 = Clock::now();
  int self_pairs = 0;
  if (params_.self_collisions) {
    const auto found = col::self_proximity(cm, x, distance, params_.self_pairs_interior_only, params_.self_edge_pair_normal_cosine);
    const auto self = physics::response::self_pairs(found, params_.friction_cloth);
    pairs.insert(pairs.end(), self.begin(), self.end());
    self_pairs = static_cast<int>(self.size());
  }
  add_seconds(extra, "proximity_self", seconds_since(t0));
  t0 = Clock::now();
  int between_pairs = 0;
  for (int o = 0; o < sim.num_cloths(); ++o) {
    if (o == c) continue;
    // The other cloth as a moving obstacle: stepped already (o < c) at its end of this step,
    // else at its linear prediction; its velocity is the friction's relative one.
    const physics::State& so = sim.state(o);
    const core::MatX3 end = o < c ? so.x : core::MatX3(so.x + dt * so.v);
    const col::ProximityBetween prox =
        col::proximity(cm, x, cloth_mesh(so, o), Eigen::MatrixXd(end), distance, params_.self_pairs_interior_only);
    const auto found = physics::response::cloth_obstacle_pairs(prox, end, so.v, params_.friction_cloth);
    pairs.insert(pairs.end(), found.begin(), found.end());
    between_pairs += static_cast<int>(found.size());
  }
  if (sim.num_cloths() > 1) add_seconds(extra, "proximity_between_cloths", seconds_since(t0));
  in.forces.repulsion_stiffness = params_.repulsion_stiffness;
  in.forces.repulsion_thickness = params_.repulsion_thickness;
  in.forces.friction_min_slip_speed = params_.friction_min_slip_speed;
  extra["proximity_pairs"] = extra.value("proximity_pairs", 0) + obstacle_pairs + self_pairs + between_pairs;
  extra["proximity_pairs_obstacle"] = extra.value("proximity_pairs_obstacle", 0) + obstacle_pairs;
  extra["proximity_pairs_self"] = extra.value("proximity_pairs_self", 0) + self_pairs;
  if (sim.num_cloths() > 1)
    extra["proximity_pairs_between_cloths"] = extra.value("proximity_pairs_between_cloths", 0) + between_pairs;
}

void CollisionStage::step(Simulation& sim, int c, double t, double dt) {
  if (!params_.enabled) return;
  if (sim.num_cloths() == 1) {
    physics::State& state = sim.state(c);
    resolve(sim, state, nullptr, &cloth_mesh(state, c), nullptr, t, dt);
    return;
  }
  if (c != sim.num_cloths() - 1) return;  // every cloth has stepped: their impacts together
  std::vector<const physics::State*> in;
  std::vector<physics::State*> out;
  std::vector<long> versions;
  for (int k = 0; k < sim.num_cloths(); ++k) {
    in.push_back(&sim.state(k));
    out.push_back(&sim.state(k));
    versions.push_back(sim.state(k).topology_version);
  }
  physics::ClothGroup group = physics::group_cloths(in);
  if (!group_mesh_ || versions != group_versions_) {
    group_mesh_ = std::make_unique<col::SweptMesh>(Eigen::MatrixXi(group.merged.faces), group.merged.num_vertices());
    group_versions_ = versions;
  }
  resolve(sim, group.merged, &group.cloth_of, group_mesh_.get(), &group, t, dt);
  physics::scatter_motion(group, out);
}

void CollisionStage::resolve(Simulation& sim, physics::State& state, const std::vector<int>* cloth_of,
                             col::SweptMesh* mesh, const physics::ClothGroup* group, double t, double dt) {
  std::vector<physics::response::ObstacleStep> obs;
  for (int k = 0; k < obstacles_.size(); ++k) {
    physics::response::ObstacleStep o;
    o.x0 = obstacles_.positions(k, t);
    o.x1 = obstacles_.moving(k) ? obstacles_.positions(k, t + dt) : o.x0;
    o.faces = obstacles_.triangles(k);
    o.mesh = obstacle_meshes_[k].get();
    o.surface = obstacle_surfaces_[k].get();
    obs.push_back(std::move(o));
  }
  const auto t0 = Clock::now();
  physics::response::ImpactZoneReport r =
      physics::response::resolve_impacts(state, obs, dt, params_, solver_, ccd_, mesh, cloth_of);
  core::json& extra = sim.telemetry_extra();
  add_seconds(extra, "impact_zones", seconds_since(t0));
  add_seconds(extra, "impact_detection", r.seconds_detection);
  add_seconds(extra, "impact_solve", r.seconds_solve);
  extra["impacts"] = extra.value("impacts", 0) + r.impacts;
  extra["impacts_self"] = extra.value("impacts_self", 0) + r.self_impacts;
  if (group) extra["impacts_between_cloths"] = extra.value("impacts_between_cloths", 0) + r.between_impacts;
  extra["impact_max_displacement"] = std::max(extra.value("impact_max_displacement", 0.0), r.max_displacement);
  extra["impact_zone_rounds"] = extra.value("impact_zone_rounds", 0) + r.rounds;
  extra["impact_zone_iterations"] = extra.value("impact_zone_iterations", 0) + r.solver_iterations;
  // A vertex of the merged cloths is named by its cloth and its index there.
  auto vertex = [&](int v) {
    if (!group) return "vertex " + std::to_string(v);
    const auto [cl, i] = group->locate(v);
    return "cloth " + std::to_string(cl) + " vertex " + std::to_string(i);
  };
  if (!r.converged) {
    throw SolverError("impact zones did not converge in " + std::to_string(r.rounds) + " rounds" +
                      (r.failed_solves ? " (stopped: " + std::to_string(params_.impact_zone_failed_rounds) +
                                             " consecutive rounds of zone solves left primitives crossing; "
                                             "collision.impact_zone_failed_rounds)"
                                       : std::string()) +
                      " (" +
                      std::to_string(r.impacts) + " impacts; worst violation " + num(r.worst_violation) + " m" +
                      (r.worst_vertex >= 0 ? " at " + vertex(r.worst_vertex) : std::string()) +
                      (r.impact_vertex >= 0 ? "; still colliding at " + vertex(r.impact_vertex) : std::string()) +
                      "; collision.impact_zone_rounds)");
  }
}

int CollisionStage::count_penetrations(Simulation& sim, double t) {
  const auto t0 = Clock::now();
  int total = 0, self = 0, between = 0;
  std::vector<Eigen::MatrixXd> xs;
  std::vector<std::unique_ptr<col::SweptMesh>> meshes;
  for (int c = 0; c < sim.num_cloths(); ++c) {
    const physics::State& s = sim.state(c);
    xs.push_back(s.x);
    meshes.push_back(std::make_unique<col::SweptMesh>(Eigen::MatrixXi(s.faces), static_cast<int>(s.x.rows())));
    col::SweptMesh& cm = *meshes.back();
    self += static_cast<int>(col::self_intersecting_face_pairs(cm, xs.back()).size());
    for (int k = 0; k < obstacles_.size(); ++k) {
      Eigen::MatrixXd ox = obstacles_.positions(k, t);
      col::SweptMesh om(Eigen::MatrixXi(obstacles_.triangles(k)), static_cast<int>(ox.rows()));
      total += static_cast<int>(col::intersecting_face_pairs(cm, xs.back(), om, ox).size());
    }
    for (int o = 0; o < c; ++o)
      between += static_cast<int>(col::intersecting_face_pairs(*meshes[o], xs[o], cm, xs.back()).size());
  }
  sim.telemetry_extra()["penetrations"] = total + self + between;
  sim.telemetry_extra()["penetrations_obstacle"] = total;
  sim.telemetry_extra()["penetrations_self"] = self;
  if (sim.num_cloths() > 1) sim.telemetry_extra()["penetrations_between_cloths"] = between;
  add_seconds(sim.telemetry_extra(), "penetration_count", seconds_since(t0));
  return total + self + between;
}

}  // namespace loom::experiments
