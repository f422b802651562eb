#include "loom/experiments/sim/remesh_stage.hpp"

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/experiments/sim/mesh_obstacle_query.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"

namespace loom::experiments {

RemeshStage::RemeshStage(const Scene& scene, const Obstacles& obstacles, bool uniform)
    : scene_(scene), obstacles_(obstacles), uniform_(uniform) {}

void RemeshStage::initialise(Simulation& sim) {
  references_.clear();
  for (int c = 0; c < sim.num_cloths(); ++c) {
    references_.push_back(core::make_reference(sim.mesh(c)));
    const remesh::RemeshParams& p = scene_.cloths[c].remesh;
    if (uniform_) {
      // The baseline: refined once to the finest size the adaptive run may use.
      remesh::remesh_static(sim.mesh(c), p, remesh::uniform_metric(p.sizing.size_min));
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
  remesh::RemeshStats st = remesh::remesh(mesh, scene_.cloths[c].remesh, ctx);
  counts[0] += st.splits;
  counts[1] += st.flips;
  counts[2] += st.collapses;
  if (scene_.collision.enabled) counts[3] += separate_from_obstacles(mesh, queries);
  sim.resync_from_mesh(c);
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
    if (mesh.pinned(v)) continue;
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
    ++moved;
  }
  return moved;
}

void RemeshStage::frame(Simulation& sim, double t) {
  if (uniform_) return;
  sim.sync_meshes();
  long counts[4] = {0, 0, 0, 0};
  for (int c = 0; c < sim.num_cloths(); ++c)
    if (scene_.cloths[c].remesh.enabled) remesh_cloth(sim, c, t, counts);
  core::json& extra = sim.telemetry_extra();
  extra["splits"] = counts[0];
  extra["flips"] = counts[1];
  extra["collapses"] = counts[2];
  extra["separation_moves"] = counts[3];
}

void RemeshStage::measure(Simulation& sim) {
  sim.sync_meshes();
  bool ok = true;
  core::json violations = core::json::array();
  for (int c = 0; c < sim.num_cloths(); ++c) {
    core::InvariantReport r = core::check_invariants(sim.mesh(c), c < static_cast<int>(references_.size()) ? &references_[c] : nullptr);
    ok &= r.ok();
    for (std::size_t i = 0; i < r.violations.size() && violations.size() < 10; ++i)
      violations.push_back({{"cloth", c}, {"kind", r.violations[i].kind}, {"where", r.violations[i].where}});
  }
  core::json& extra = sim.telemetry_extra();
  extra["invariants_ok"] = ok;
  if (!ok) extra["invariant_violations"] = violations;
  if (sim.num_cloths() > 0) extra["quality"] = remesh::quality_to_json(remesh::measure_quality(sim.mesh(0)));
}

}  // namespace loom::experiments
