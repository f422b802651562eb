#pragma once
// Separation after remeshing (METHOD.md §3, last paragraph; solved with §6). A remesh can leave
// the cloth intersecting an obstacle or itself. The exact triangle tests find every intersecting
// face pair; each pair becomes linear separation constraints n · (Σ w_k x_k) >= δ (δ =
// projection_thickness) and the least-motion problem
//   min Σ (m_i/m̄) |x_i - x̃_i|²/2   subject to those constraints
// is solved by the augmented-Lagrangian solver; detection and solve repeat for `rounds` rounds,
// constraints accumulating. The side of each pair:
//  - cloth-obstacle: obstacles are closed and outward facing, so the cloth belongs outside. Cloth
//    vertices of the face lying behind the obstacle face (projecting into it) must be δ in front
//    of it along its outward normal; obstacle vertices piercing the cloth face must have the cloth
//    face δ in front of them along the obstacle's outward vertex normal.
//  - cloth-cloth: the side each face was on before remeshing, from a caller-given lookup of the
//    pre-remesh position and normal at a material point; without a lookup (or when it fails), the
//    side of the two faces' current centroids along their normals.
// CGAL-free.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "loom/core/mesh_arrays.hpp"
#include "loom/core/params_io.hpp"
#include "loom/physics/constraint_solver.hpp"

namespace loom::physics::response {

// Filled from the scene's CollisionParams (separation_rounds, projection_thickness,
// self_collisions), which document them; the defaults here equal those.
struct SeparationParams {
  int rounds = 10;                       // detect/solve rounds (METHOD.md §3 separation)
  double projection_thickness = 0.0005;  // m, δ (METHOD.md §5)
  bool self_collisions = true;           // separate cloth-cloth pairs too
};

// A static obstacle: world positions (n x 3) and outward-facing triangles (m x 3).
struct SeparationObstacle {
  core::MatX3 x;
  core::MatX3i faces;
};

// Pre-remesh lookup: material point u of cloth face `face` -> world position and unit normal of
// the pre-remesh cloth at that point; returns false when u lies outside the pre-remesh mesh. The
// face says which cloth u belongs to when several are separated together (`cloth_of` below).
using PreRemeshLookup =
    std::function<bool(int face, const Eigen::Vector2d& u, Eigen::Vector3d& x, Eigen::Vector3d& n)>;

// The cloth, as flat arrays (rows of x, u, mass, pinned are vertices).
struct SeparationCloth {
  core::MatX3* x = nullptr;          // moved in place
  const core::MatX2* u = nullptr;    // material coordinates (for the lookup)
  const core::MatX3i* faces = nullptr;
  const Eigen::VectorXd* mass = nullptr;
  const std::vector<std::uint8_t>* pinned = nullptr;
  // Several cloths merged into these arrays (physics/cloth_group.hpp): per vertex, the cloth it
  // belongs to. When given, face pairs of two different cloths are always separated
  // (self_collisions governs only the pairs within one cloth), and only pairs with a face of
  // cloth `own` are looked for: the remeshed cloth is separated from the others, which the
  // caller pins, and whose pairs among themselves and with obstacles are not this remesh's.
  const std::vector<int>* cloth_of = nullptr;
  int own = 0;
  // Seams (physics/state.hpp): the faces' corner material coordinates, used instead of u for
  // the lookup's material points when given.
  const core::MatX6* face_u = nullptr;
};

// One linear separation constraint n · Σ w_k x_k >= δ + offset, over up to 6 cloth vertices
// (-1 for unused); `offset` holds n · (obstacle point) for cloth-obstacle constraints.
struct SeparationConstraint {
  std::array<int, 6> cloth{{-1, -1, -1, -1, -1, -1}};
  std::array<double, 6> w{};
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
};

struct SeparationReport {
  int pairs = 0;            // intersecting face pairs found, summed over rounds
  int rounds = 0;           // rounds performed (detections that found pairs)
  bool converged = true;    // no intersecting pair is left
  int constraints = 0;      // constraints built, summed
  int unsolvable = 0;       // constraints with no free (unpinned) vertex
  double worst_violation = 0;  // largest violation left by a solve (m)
  int remaining_obstacle = 0;  // intersecting cloth-obstacle pairs left
  int remaining_self = 0;      // intersecting cloth-cloth pairs left
  std::string first_remaining;  // ", first: cloth face F and obstacle K face G" (or cloth face G), else empty
};

// The least-motion problem (METHOD.md §5, §3) shared by separation and impact zones: over the free
// (unpinned) vertices of the constraints,
// in increasing vertex order: min Σ (m_i/m̄) |x_i - x̃_i|²/2, g_j = δ + offset_j - n_j · Σ w x.
class SeparationProblem : public ConstrainedProblem {
 public:
  SeparationProblem(const std::vector<SeparationConstraint>& constraints, const SeparationCloth& cloth,
                    const core::MatX3& target, double delta);
  const std::vector<int>& vertices() const { return verts_; }
  int num_variables() const override { return 3 * static_cast<int>(verts_.size()); }
  int num_constraints() const override { return static_cast<int>(cons_.size()); }
  double objective(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) const override;
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g, std::vector<SparseGradient>* gradients) const override;

 private:
  const std::vector<SeparationConstraint>& cons_;
  double delta_;
  std::map<int, int> local_;
  std::vector<int> verts_;
  std::vector<double> weight_;
  std::vector<Eigen::Vector3d> target_;
  std::vector<double> fixed_;
};

// Constraints for one cloth face f (cloth vertices) against obstacle face o. Exposed for tests.
std::vector<SeparationConstraint> obstacle_pair_constraints(const core::MatX3& x, const core::MatX3i& faces, int f,
                                                            const SeparationObstacle& obstacle,
                                                            const core::MatX3& obstacle_vertex_normals, int o,
                                                            double delta);
// Constraints for cloth faces f, g; `side` is +1 when f belongs on the positive side of g.
std::vector<SeparationConstraint> self_pair_constraints(const core::MatX3& x, const core::MatX3i& faces, int f, int g,
                                                        double side, double delta);

// Moves the unpinned cloth vertices the least (mass-weighted) so that no face pair intersects.
// Throws loom::Error naming the array when sizes disagree. Never throws for non-convergence.
SeparationReport separate(const SeparationCloth& cloth, const std::vector<SeparationObstacle>& obstacles,
                          const SeparationParams& params, const ConstraintSolverParams& solver,
                          const PreRemeshLookup* lookup = nullptr);

}  // namespace loom::physics::response
