#include "loom/experiments/sim/remesh_stage.hpp"

#include <chrono>
#include <optional>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/material_grid.hpp"
#include "loom/experiments/sim/mesh_obstacle_query.hpp"
#include "loom/physics/cloth_group.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"

#include <algorithm>
#include <cmath>

namespace loom::experiments {

namespace {

// The pre-remesh cloth located by material point (METHOD.md §3 separation): the face of the
// material grid's cell with the largest smallest barycentric weight (the containing face when
// there is one), its interpolated world position and unit normal.
bool locate_before(const core::MaterialGrid& grid, const physics::State& s, const Eigen::Vector2d& u,
                   Eigen::Vector3d& x, Eigen::Vector3d& n) {
  Eigen::Vector3d w;
  const int f = grid.best_in_cell(u, w);
  if (f < 0) return false;
  const Eigen::Vector3d p0 = s.x.row(s.faces(f, 0)).transpose(), p1 = s.x.row(s.faces(f, 1)).transpose(),
                        p2 = s.x.row(s.faces(f, 2)).transpose();
  x = w[0] * p0 + w[1] * p1 + w[2] * p2;
  n = (p1 - p0).cross(p2 - p0);
  if (!(n.norm() > 0)) return false;
  n.normalize();
  return true;
}

// The world point and unit normal of face f of state s at material point u (barycentric in
// the face's material triangle, extrapolated outside it).
bool point_in_face(const physics::State& s, int f, const Eigen::Vector2d& u, Eigen::Vector3d& x, Eigen::Vector3d& n) {
  const Eigen::Vector2d a = physics::corner_u(s, f, 0), b = physics::corner_u(s, f, 1), d = physics::corner_u(s, f, 2);
  const double det = (b - a).x() * (d - a).y() - (b - a).y() * (d - a).x();
  if (!(std::abs(det) > 0)) return false;
  const Eigen::Vector2d r = u - a;
  const double wb = (r.x() * (d - a).y() - r.y() * (d - a).x()) / det;
  const double wd = ((b - a).x() * r.y() - (b - a).y() * r.x()) / det;
  const Eigen::Vector3d p0 = s.x.row(s.faces(f, 0)).transpose(), p1 = s.x.row(s.faces(f, 1)).transpose(),
                        p2 = s.x.row(s.faces(f, 2)).transpose();
  x = (1 - wb - wd) * p0 + wb * p1 + wd * p2;
  n = (p1 - p0).cross(p2 - p0);
  if (!(n.norm() > 0)) return false;
  n.normalize();
  return true;
}

// The material grid of a state's faces. With seams (physics/state.hpp) over the faces' own
// corners: face f of the grid is face f of the state, its corners rows 3f, 3f + 1, 3f + 2.
core::MaterialGrid material_grid_of(const physics::State& s) {
  if (s.face_u.rows() == 0) return core::MaterialGrid(s.u, s.faces);
  const int m = s.num_faces();
  core::MatX2 u(3 * m, 2);
  core::MatX3i faces(m, 3);
  for (int f = 0; f < m; ++f)
    for (int k = 0; k < 3; ++k) {
      u.row(3 * f + k) = physics::corner_u(s, f, k).transpose();
      faces(f, k) = 3 * f + k;
    }
  return core::MaterialGrid(u, faces);
}

// Runs one remesh of cloth c; its RemeshError (a refused estimate, a loop at its bound, a
// non-finite field) names the cloth.
template <class F>
remesh::RemeshStats remesh_named(int c, F&& run) {
  try {
    return run();
  } catch (const RemeshError& e) {
    throw RemeshError("remeshing cloth " + std::to_string(c) + " (cloths[" + std::to_string(c) + "].remesh): " + e.what());
  }
}

}  // namespace

RemeshStage::RemeshStage(const Scene& scene, const Obstacles& obstacles, bool uniform)
    : scene_(scene), obstacles_(obstacles), uniform_(uniform) {}

void RemeshStage::initialise(Simulation& sim) {
  references_.clear();
  for (int c = 0; c < sim.num_cloths(); ++c) {
    references_.push_back(core::make_reference(sim.mesh(c)));
    const remesh::RemeshParams& p = scene_.cloths[c].remesh;
    if (uniform_ || p.uniform_once) {
      // The baseline: refined once to the finest size the adaptive run may use.
      remesh_named(c, [&] { return remesh::remesh_static(sim.mesh(c), p, remesh::uniform_metric(p.sizing.size_min)); });
      sim.resync_from_mesh(c);
    } else if (p.enabled) {
      long counts[4] = {0, 0, 0, 0};
      remesh_cloth(sim, c, 0.0, counts);
    }
  }
  measure(sim);
}

void RemeshStage::remesh_cloth(Simulation& sim, int c, double t, long counts[4]) {
  core::ClothMesh& mesh = sim.mesh(c);
  std::vector<std::unique_ptr<MeshObstacleQuery>> queries;
  remesh::SizingContext ctx;
  ctx.repulsion_thickness = scene_.collision.repulsion_thickness;
  for (int k = 0; k < obstacles_.size(); ++k) {
    queries.push_back(std::make_unique<MeshObstacleQuery>(obstacles_.positions(k, t), obstacles_.triangles(k)));
    ctx.obstacles.push_back(queries.back().get());
  }
  const physics::State before = sim.state(c);  // pre-remesh u, x, faces for the side lookup
  // The pre-remesh mesh, intersection-free at the end of the time steps: kept if the separation
  // after this remesh fails (collision.separation_rollback).
  std::optional<core::ClothMesh> saved;
  if (scene_.collision.enabled && scene_.collision.separation_rollback) saved.emplace(mesh);
  const remesh::RemeshParams& rp = scene_.cloths[c].remesh;
  // A released handle clears `preserved` on its vertices; the boundary corners among them stay kept.
  core::mark_reference_corners(mesh, references_[c]);
  // Refused before splitting when the sizing field asks for more than remesh.max_faces triangles.
  remesh::RemeshStats st = remesh_named(c, [&] { return remesh::remesh(mesh, rp, ctx); });
  counts[0] += st.splits;
  counts[1] += st.flips;
  counts[2] += st.collapses;
  improve_.relocations += st.relocations;
  improve_.swaps += st.quality_swaps;
  improve_.corner_splits += st.corner_splits;
  improve_.worst_collapses += st.worst_collapses;
  improve_.seconds += st.improve_seconds;
  improve_.world_max = std::max(improve_.world_max, st.relocation_world_max);
  bound_hits_ += st.flip_caps + (st.collapses_left > 0);
  world_refused_[0] += st.world_refused_flips;
  world_refused_[1] += st.world_refused_collapses;
  if (c == 0) {
    const remesh::SizingStats& z = st.sizing;
    sim.telemetry_extra()["sizing_dominant"] = {
        {"curvature_dihedral", z.curvature_dihedral}, {"curvature_normals", z.curvature_normals},
        {"compression", z.compression}, {"velocity", z.velocity}, {"obstacle", z.obstacle}, {"none", z.none},
        {"at_size_min", z.at_size_min}};
  }
  auto t0 = std::chrono::steady_clock::now();
  if (scene_.collision.enabled) counts[3] += separate_from_obstacles(mesh, queries);
  double separation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sim.resync_from_mesh(c);
  t0 = std::chrono::steady_clock::now();
  if (scene_.collision.enabled && !separate_face_pairs(sim, c, t, before)) {
    mesh = *saved;
    sim.resync_from_mesh(c);
    ++separation_totals_.rollbacks;
  }
  separation_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sim.add_hook_seconds("separation", separation_s);
}

// METHOD.md §3, separation after remeshing, for intersecting face pairs, on the resynced state.
bool RemeshStage::separate_face_pairs(Simulation& sim, int c, double t, const physics::State& before) {
  physics::State& s = sim.state(c);
  physics::response::SeparationParams params;
  params.projection_thickness = scene_.collision.projection_thickness;
  params.self_collisions = scene_.collision.self_collisions;
  params.rounds = scene_.collision.separation_rounds;
  std::vector<physics::response::SeparationObstacle> obstacles;
  for (int k = 0; k < obstacles_.size(); ++k) obstacles.push_back({obstacles_.positions(k, t), obstacles_.triangles(k)});
  const core::MaterialGrid grid = material_grid_of(before);
  const core::MatX3 start = s.x;
  physics::response::SeparationReport r;
  if (sim.num_cloths() == 1) {
    const physics::response::PreRemeshLookup lookup = [&grid, &before](int, const Eigen::Vector2d& u,
                                                                       Eigen::Vector3d& x, Eigen::Vector3d& n) {
      return locate_before(grid, before, u, x, n);
    };
    physics::response::SeparationCloth cloth{&s.x, &s.u, &s.faces, &s.mass, &s.pinned};
    if (s.face_u.rows() > 0) cloth.face_u = &s.face_u;
    r = physics::response::separate(cloth, obstacles, params, scene_.solver, &lookup);
  } else {
    // Separated from the other cloths too (held in place: pinned in the merged arrays). Their
    // faces did not change in this remesh, so their "pre-remesh" point is the one in that face.
    std::vector<const physics::State*> all;
    for (int k = 0; k < sim.num_cloths(); ++k) all.push_back(&sim.state(k));
    physics::ClothGroup group = physics::group_cloths(all);
    physics::State& m = group.merged;
    for (int v = 0; v < m.num_vertices(); ++v)
      if (group.cloth_of[v] != c) m.pinned[v] = 1;
    const physics::response::PreRemeshLookup lookup = [&](int face, const Eigen::Vector2d& u, Eigen::Vector3d& x,
                                                          Eigen::Vector3d& n) {
      const auto [cl, f] = group.locate_face(face);
      if (cl == c) return locate_before(grid, before, u, x, n);
      return point_in_face(m, face, u, x, n);
    };
    physics::response::SeparationCloth cloth{&m.x, &m.u, &m.faces, &m.mass, &m.pinned, &group.cloth_of, c};
    if (m.face_u.rows() > 0) cloth.face_u = &m.face_u;
    r = physics::response::separate(cloth, obstacles, params, scene_.solver, &lookup);
    s.x = m.x.middleRows(group.offset[c], s.num_vertices());
  }
  for (int v = 0; v < s.num_vertices(); ++v)
    if (s.x.row(v) != start.row(v)) s.x0.row(v) = s.x.row(v);
  separation_totals_.pairs += r.pairs;
  separation_totals_.rounds = std::max(separation_totals_.rounds, r.rounds);
  separation_totals_.converged &= r.converged;
  if (!r.converged && scene_.collision.separation_rollback) return false;
  if (!r.converged)
    throw SolverError("separation after remeshing cloth " + std::to_string(c) + " did not converge in " +
                      std::to_string(params.rounds) + " rounds: " + std::to_string(r.remaining_obstacle) +
                      " cloth-obstacle and " + std::to_string(r.remaining_self) +
                      " cloth-cloth face pairs still intersect" + r.first_remaining +
                      " (collision.separation_rounds)");
  return true;
}

// METHOD.md §3, separation after remeshing, for obstacles: a split places its vertex at the
// midpoint of a chord, which can lie inside a curved obstacle the cloth rests on. Obstacles are
// closed and outward facing, so the side is known: every vertex closer than
// projection_thickness to an obstacle's surface (or inside it) moves out along the nearest
// face's normal to that distance. Returns the number of vertices moved.
long RemeshStage::separate_from_obstacles(core::ClothMesh& mesh,
                                          const std::vector<std::unique_ptr<MeshObstacleQuery>>& queries) const {
  const double delta = scene_.collision.projection_thickness;
  const double reach = scene_.collision.repulsion_thickness;
  long moved = 0;
  for (core::VertexId v : mesh.mesh().vertices()) {
    // A seam's world node moves as one: from its first vertex, unless any of its vertices is pinned.
    const int node = mesh.node(v);
    if (node >= 0 && mesh.node_vertices(node).front() != v) continue;
    bool pinned = mesh.pinned(v);
    if (node >= 0)
      for (core::VertexId w : mesh.node_vertices(node)) pinned |= mesh.pinned(w);
    if (pinned) continue;
    const core::Point3& p = mesh.x(v);
    Eigen::Vector3d x(p.x(), p.y(), p.z());
    bool changed = false;
    for (const auto& q : queries) {
      auto n = q->nearest(x, reach);
      if (!n) continue;
      const double side = (x - n->point).dot(n->normal);
      if (side >= delta) continue;
      x = n->point + delta * n->normal;
      changed = true;
    }
    if (!changed) continue;
    mesh.x(v) = core::Point3(x.x(), x.y(), x.z());
    mesh.x0(v) = mesh.x(v);
    if (node >= 0)
      for (core::VertexId w : mesh.node_vertices(node)) mesh.x(w) = mesh.x(v), mesh.x0(w) = mesh.x0(v);
    ++moved;
  }
  return moved;
}

void RemeshStage::frame(Simulation& sim, double t) {
  if (uniform_) return;
  sim.sync_meshes();
  long counts[4] = {0, 0, 0, 0};
  separation_totals_ = SeparationTotals{};
  improve_ = ImproveTotals{};
  bound_hits_ = 0;
  world_refused_[0] = world_refused_[1] = 0;
  for (int c = 0; c < sim.num_cloths(); ++c)
    if (scene_.cloths[c].remesh.enabled && !scene_.cloths[c].remesh.uniform_once) remesh_cloth(sim, c, t, counts);
  core::json& extra = sim.telemetry_extra();
  extra["splits"] = counts[0];
  extra["flips"] = counts[1];
  extra["collapses"] = counts[2];
  extra["separation_moves"] = counts[3];
  extra["separation_pairs"] = separation_totals_.pairs;
  extra["separation_rounds"] = separation_totals_.rounds;
  extra["separation_converged"] = separation_totals_.converged;
  extra["remesh_rollbacks"] = separation_totals_.rollbacks;
  extra["remesh_bound_hits"] = bound_hits_;
  extra["world_refused_flips"] = world_refused_[0];
  extra["world_refused_collapses"] = world_refused_[1];
  // The quality passes (remesh.improve): counts, wall time (inside the remeshing phase) and the
  // largest world displacement a relocation caused this frame.
  extra["relocations"] = improve_.relocations;
  extra["quality_swaps"] = improve_.swaps;
  extra["corner_splits"] = improve_.corner_splits;
  extra["worst_collapses"] = improve_.worst_collapses;
  extra["improve_s"] = improve_.seconds;
  extra["relocation_world_max"] = improve_.world_max;
}

void RemeshStage::measure(Simulation& sim) {
  sim.sync_meshes();
  bool ok = true;
  core::json violations = core::json::array();
  for (int c = 0; c < sim.num_cloths(); ++c) {
    // The vertices remeshing must keep are those the handles hold now (a released handle's go).
    if (c < static_cast<int>(references_.size())) {
      references_[c].pinned_u.clear();
      for (const Eigen::Vector2d& u : sim.held_material_points(c)) references_[c].pinned_u.push_back(u);
    }
    core::InvariantReport r = core::check_invariants(sim.mesh(c), c < static_cast<int>(references_.size()) ? &references_[c] : nullptr);
    ok &= r.ok();
    for (std::size_t i = 0; i < r.violations.size() && violations.size() < 10; ++i)
      violations.push_back({{"cloth", c}, {"kind", r.violations[i].kind}, {"where", r.violations[i].where}});
  }
  core::json& extra = sim.telemetry_extra();
  extra["invariants_ok"] = ok;
  if (!ok) extra["invariant_violations"] = violations;
  // Seams: the largest world distance between two material vertices of one node (0 exactly when
  // the seams are closed), and the sewn edges, over all cloths.
  double gap = 0;
  long sewn = 0;
  bool seams = false;
  for (int c = 0; c < sim.num_cloths(); ++c) {
    const core::ClothMesh& m = sim.mesh(c);
    if (!m.has_seams()) continue;
    seams = true;
    for (auto h : m.mesh().halfedges()) sewn += m.seam(h);
    for (auto v : m.mesh().vertices())
      if (m.node(v) >= 0)
        gap = std::max(gap, std::sqrt(CGAL::squared_distance(m.x(v), m.x(m.node_vertices(m.node(v)).front()))));
  }
  if (seams) {
    extra["seam_gap_max"] = gap;
    extra["sewn_edges"] = sewn / 2;
  }
  if (sim.num_cloths() > 0) extra["quality"] = remesh::quality_to_json(remesh::measure_quality(sim.mesh(0)));
}

}  // namespace loom::experiments
