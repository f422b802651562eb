#pragma once
// Non-rigid impact zones (METHOD.md §5, Harmon et al. 2008) on flat arrays. After the implicit
// step has moved the cloth from x0 to x, continuous collision detection finds every vertex-face
// and edge-edge impact (cloth-cloth and cloth-obstacle) on the linear trajectories; impacts
// sharing a cloth vertex merge into zones; each zone solves
//   min Σ (m_i/m̄) |x_i - x̃_i|²/2   s.t.   n_j · Σ_k w_jk x_k >= δ   for each impact j
// with the augmented-Lagrangian solver (METHOD.md §6), δ = projection_thickness. Detection and
// solves repeat until no new impact is found or impact_zone_rounds is spent; zones and their
// impacts accumulate across rounds. The normal of a cloth-cloth impact is the CCD's plane normal,
// oriented by the side the primitives were on at the start of the step; that of a
// cloth-obstacle impact is the obstacle's outward normal at the feature hit (face, edge or
// vertex normal; collision::ObstacleSurface),
// because the side of an obstacle is known, while the plane of two nearly parallel edges (a cloth
// edge sliding over a finely tessellated obstacle) can point anywhere, even inward, and then
// holds the cloth inside or drags it sideways. CGAL-free.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/ccd.hpp"
#include "loom/physics/collision/obstacle_surface.hpp"
#include "loom/physics/constraint_solver.hpp"
#include "loom/physics/params.hpp"
#include "loom/physics/state.hpp"

namespace loom::physics::response {

// A rigid obstacle during one step: positions at its start and end (n x 3) and its triangles
// (consistently oriented, facing the cloth: collision::obstacle_orientation_problem). `mesh`
// and `surface`, when given, are the caller's caches for these triangles (kept across steps: the
// topology never changes); the surface is updated here to x1. Without them they are built.
struct ObstacleStep {
  MatX3 x0, x1;
  MatX3i faces;
  collision::SweptMesh* mesh = nullptr;
  collision::ObstacleSurface* surface = nullptr;
};

// One impact: up to four participants with weights (Σ w_k x_k is the separation vector: vertex
// minus face point, or edge point minus edge point) and a unit normal oriented from the second
// primitive towards the first (for obstacles: towards the cloth's side, see above). `cloth[k]` is a cloth vertex index, or
// -1 when participant k belongs to an obstacle; `fixed` is n · Σ (obstacle w_k x_k at step end).
struct Impact {
  std::array<int, 4> cloth{{-1, -1, -1, -1}};
  std::array<double, 4> w{};
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double fixed = 0.0;
  double toi = 1.0;
  bool self = false;  // cloth-cloth
};

struct ImpactZoneReport {
  int rounds = 0;             // detect/solve rounds performed
  int impacts = 0;            // impacts found, summed over rounds
  int self_impacts = 0;       // of which cloth-cloth
  int between_impacts = 0;    // of which between two different cloths (with `cloth_of`)
  int zones = 0;              // zones solved in the last round
  int solver_iterations = 0;  // augmented-Lagrangian inner iterations, summed
  bool converged = true;      // the last detection found no impact
  bool failed_solves = false; // stopped after impact_zone_failed_rounds rounds of failed zone solves
  int unsolvable = 0;         // impacts with no free vertex (e.g. a pin inside an obstacle)
  double worst_violation = 0; // largest constraint violation left by a zone solve (m)
  int worst_vertex = -1;      // a cloth vertex of that constraint
  int impact_vertex = -1;     // when not converged: a cloth vertex of an impact still found
  double max_displacement = 0;  // largest distance a vertex was moved from the prediction (m)
  double seconds_detection = 0, seconds_solve = 0;  // CCD (broad and narrow phase), zone solves
};

// All impacts of the step x0 -> x (cloth) and the obstacles' motions, in a fixed order.
// `cloth_mesh`, when given, is the caller's swept mesh for `faces` (reused across rounds);
// `active`, when given, restricts the tests to pairs with an active cloth vertex.
// `cloth_of`, when given, says which of several cloths merged into these arrays each vertex
// belongs to (physics/cloth_group.hpp): impacts between different cloths are then found even
// without self_collisions, which only governs the pairs within one cloth.
std::vector<Impact> find_impacts(const MatX3& x0, const MatX3& x, const MatX3i& faces,
                                 const std::vector<ObstacleStep>& obstacles, bool self_collisions,
                                 const collision::CcdParams& ccd, collision::SweptMesh* cloth_mesh = nullptr,
                                 const std::vector<std::uint8_t>* active = nullptr,
                                 const std::vector<int>* cloth_of = nullptr);

// Resolves the step's impacts in place: moves state.x (from the integrator's prediction) and
// adds Δx/dt to state.v for every moved vertex; state.x0 is the start of the step. Pinned
// vertices never move. Never throws for failure: the report says whether it converged.
// `cloth_mesh`, when given, is the caller's swept mesh for state.faces (kept across steps);
// `cloth_of` as for find_impacts (several cloths merged into `state`).
ImpactZoneReport resolve_impacts(State& state, const std::vector<ObstacleStep>& obstacles, double dt,
                                 const CollisionParams& collision, const ConstraintSolverParams& solver,
                                 const collision::CcdParams& ccd, collision::SweptMesh* cloth_mesh = nullptr,
                                 const std::vector<int>* cloth_of = nullptr);

}  // namespace loom::physics::response
