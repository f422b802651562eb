#pragma once
// Remeshing in the simulation loop (METHOD.md §3, §4 step 6; ARCHITECTURE.md data flow): every
// frame, each cloth whose remesh.enabled is set is synchronised onto its ClothMesh, its sizing
// field computed (obstacles enter through mesh obstacle queries at their current pose), remeshed,
// checked by the invariant checker against its start-up reference, and re-exported to physics
// (index map, rest data and masses rebuilt). Start-up remeshes the initial mesh to its initial
// sizing field; the uniform baseline instead refines once to size_min and never remeshes again.
// After remeshing, separation (METHOD.md §3): vertices pushed out of obstacles, then every
// intersecting face pair (cloth-obstacle, cloth-cloth) separated by physics::response::separate,
// the cloth-cloth side taken from the pre-remesh mesh at the same material point.
// Telemetry per frame: splits, flips, collapses, separation_moves, separation_pairs,
// separation_rounds, separation_converged, remesh_bound_hits (loop bounds of the remesher that
// stopped a loop, RemeshStats::hit_bounds), sizing_dominant (remesh::SizingStats of cloth 0: the
// area share each criterion drives, and the share at size_min), quality
// (remesh::quality_to_json of cloth 0), invariants_ok. CGAL-free header.
#include <memory>
#include <vector>

#include "loom/core/invariants.hpp"
#include "loom/experiments/sim/mesh_obstacle_query.hpp"
#include "loom/experiments/sim/obstacles.hpp"
#include "loom/experiments/sim/simulation.hpp"
#include "loom/physics/response/separation.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::experiments {

class RemeshStage {
 public:
  // `uniform`: the fixed-mesh baseline at size_min (METHOD.md §8).
  RemeshStage(const Scene& scene, const Obstacles& obstacles, bool uniform);
  // Start-up remeshing of every cloth (before frame 0 is written).
  void initialise(Simulation& sim);
  // Remeshes every adaptive cloth at time t and records telemetry (called from the frame hook).
  void frame(Simulation& sim, double t);
  // Quality and invariants of the current meshes into the telemetry extras (every frame).
  void measure(Simulation& sim);

 private:
  void remesh_cloth(Simulation& sim, int c, double t, long counts[4]);
  long separate_from_obstacles(core::ClothMesh& mesh,
                               const std::vector<std::unique_ptr<MeshObstacleQuery>>& queries) const;
  // Face-pair separation of cloth c after its remesh; `before` is its pre-remesh state.
  // Returns false when it did not converge and the rollback policy applies (else throws).
  bool separate_face_pairs(Simulation& sim, int c, double t, const physics::State& before);
  struct SeparationTotals {
    long pairs = 0;
    int rounds = 0;
    bool converged = true;
    long rollbacks = 0;  // remeshes undone because their separation did not converge
  };
  const Scene& scene_;
  SeparationTotals separation_totals_;
  // This frame's remesher loop bounds hit (flip loops stopped by flip_round_factor, collapse
  // loops by collapse_rounds_max with collapses left): telemetry remesh_bound_hits.
  long bound_hits_ = 0;
  // This frame's flips and collapses refused by the world-deviation bounds, over all cloths
  // (telemetry world_refused_flips, world_refused_collapses).
  long world_refused_[2] = {0, 0};
  // This frame's quality passes over all cloths (telemetry relocations, quality_swaps,
  // corner_splits, worst_collapses, improve_s, relocation_world_max).
  struct ImproveTotals {
    long relocations = 0, swaps = 0, corner_splits = 0, worst_collapses = 0;
    double seconds = 0, world_max = 0;
  };
  ImproveTotals improve_;
  const Obstacles& obstacles_;
  bool uniform_;
  std::vector<core::InvariantReference> references_;
};

}  // namespace loom::experiments
