#pragma once
// Collisions in the simulation loop (METHOD.md §4 step 5, §5): after each cloth's implicit step,
// impact zones make the step collision-free against the obstacles (at their scripted poses) and
// the cloth itself; a step whose impact zones do not converge fails and is retried with a
// smaller time step. At each frame end, penetrations (intersecting cloth-obstacle and cloth-cloth
// face pairs, exact predicates) are counted for telemetry. Before each cloth's step, proximity
// pairs within 2 x repulsion_thickness (cloth-obstacle and, with self_collisions, cloth-cloth)
// become repulsion and friction terms of the implicit solve. CGAL-free header.
//
// Several cloths (issue 14): each keeps its own implicit solve, and the collision stage sees them
// together. Before cloth c's step its proximity pairs with every other cloth become repulsion
// and friction terms with the other cloth held as a moving obstacle: cloths stepped before c at
// the end of this step, cloths after it at their linear prediction x + dt v (Gauss-Seidel over
// the cloths, as the pairs of an obstacle use its end-of-step pose). After the last cloth's step
// one impact-zone solve runs on all cloths merged (physics/cloth_group.hpp), so impacts between
// cloths join the zones of either cloth and are solved with both sides free; self_collisions
// governs only the pairs within one cloth. Penetrations between cloths are counted as well.
#include "loom/experiments/sim/obstacles.hpp"
#include "loom/experiments/sim/simulation.hpp"
#include <memory>
#include <vector>

#include "loom/physics/cloth_group.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/ccd.hpp"
#include "loom/physics/collision/obstacle_surface.hpp"

namespace loom::experiments {

class CollisionStage {
 public:
  explicit CollisionStage(const Scene& scene);
  ~CollisionStage();
  // Installs the pre-step and step hooks on `sim` and counts into this frame's telemetry (keys
  // `proximity_pairs`, `impacts`, `impact_zone_rounds`, `impact_zone_iterations`).
  void attach(Simulation& sim);
  // Counts intersecting face pairs of every cloth against every obstacle at time t, within each
  // cloth and between every two cloths; writes `penetrations` (and its parts
  // `penetrations_obstacle`, `penetrations_self`, `penetrations_between_cloths`) into the
  // telemetry extras and returns it.
  int count_penetrations(Simulation& sim, double t);
  const Obstacles& obstacles() const { return obstacles_; }

 private:
  void step(Simulation& sim, int cloth, double t, double dt);
  // The impact zones of one cloth, or (after the last cloth's step) of all cloths merged.
  void resolve(Simulation& sim, physics::State& state, const std::vector<int>* cloth_of,
               physics::collision::SweptMesh* mesh, const physics::ClothGroup* group, double t, double dt);
  // Proximity pairs of cloth c at its current positions against the obstacles at time t (with
  // their velocities over [t, t + dt]) and itself, as repulsion pairs in `in.forces`.
  void add_repulsion(Simulation& sim, int cloth, double t, double dt, physics::StepInputs& in);
  // The swept mesh of cloth c, rebuilt when its topology changes (a remesh), else refitted.
  physics::collision::SweptMesh& cloth_mesh(const physics::State& s, int c);
  struct CachedMesh {
    std::unique_ptr<physics::collision::SweptMesh> mesh;
    long topology_version = -1;
  };
  Obstacles obstacles_;
  // Per obstacle, kept for the whole run (an obstacle's triangles never change).
  std::vector<std::unique_ptr<physics::collision::SweptMesh>> obstacle_meshes_;
  std::vector<std::unique_ptr<physics::collision::ObstacleSurface>> obstacle_surfaces_;
  std::vector<CachedMesh> cloth_meshes_;
  // The merged cloths' swept mesh, rebuilt when any cloth's topology changes.
  std::unique_ptr<physics::collision::SweptMesh> group_mesh_;
  std::vector<long> group_versions_;
  physics::CollisionParams params_;
  physics::ConstraintSolverParams solver_;
  physics::collision::CcdParams ccd_;
};

}  // namespace loom::experiments
