#pragma once
// Proximity repulsion and friction (METHOD.md §5) as local kernels on flat arrays. A proximity
// pair (vertex-face or edge-edge, cloth-cloth or cloth-obstacle) within d = 2 x
// repulsion_thickness is a one-sided constraint g = n · Σ_k w_k x_k + fixed - d >= 0 with the
// pair's normal n held fixed for the step; its penalty k v³/(6d) on the violation v = max(-g, 0)
// enters the implicit solve with its Hessian (k v/d) (w ⊗ n)(w ⊗ n)ᵀ, which is positive
// semi-definite. Friction is implicit Coulomb: a damping force on the pair's relative tangential
// velocity, -c (I - n nᵀ) Σ w v with c = min(μ f_n / |v_t|, m_eff / dt), so that it never does
// more than stop the relative sliding in one step. CGAL-free.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "loom/physics/collision/proximity.hpp"
#include "loom/physics/params.hpp"
#include "loom/physics/state.hpp"

namespace loom::physics::response {

struct RepulsionPair {
  std::array<int, 4> cloth{{-1, -1, -1, -1}};  // cloth vertex per participant, -1 for obstacle
  std::array<double, 4> w{};
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit, from the second primitive to the first
  double fixed = 0.0;      // n · Σ (obstacle w_k x_k) at the end of the step (m)
  Eigen::Vector3d fixed_velocity = Eigen::Vector3d::Zero();  // Σ (obstacle w_k v_k) (m/s)
  double friction = 0.0;   // μ
  bool self = false;
};

// Penalty of one pair at positions x (n x 3 cloth positions). Returns the energy (J); adds the
// force -∇E into `force` (3n) and, when `hessian` is given, the 12 x 12 local Hessian over the
// pair's participants (rows of obstacle participants are zero).
double repulsion_energy(const RepulsionPair& p, const MatX3& x, double stiffness, double d,
                        Eigen::VectorXd* force, Eigen::Matrix<double, 12, 12>* hessian);

// Normal force magnitude k v²/(2d) of a pair at positions x (N), with the obstacle part `fixed`.
double repulsion_normal_force(const RepulsionPair& p, const MatX3& x, double stiffness, double d);

// The friction damping coefficient c of a pair (kg/s): c = min(μ f_n / |v_t|, m_eff / dt), with
// f_n the pair's penalty force at cloth positions `x` (its `fixed` obstacle part) and v_t the
// relative tangential velocity at the state's velocities; the local 12 x 12 damping matrix is
// c (w ⊗ T)(w ⊗ T)ᵀ with T = I - n nᵀ.
double friction_coefficient(const RepulsionPair& p, const MatX3& x, const State& s, double stiffness, double d,
                            double dt, double min_slip_speed);

// Pairs from the proximity queries: cloth self pairs (indices into the cloth) and cloth-obstacle
// pairs, in a fixed order, with their normals. For obstacles `obstacle_x_end` (m x 3) gives the
// fixed part (collision::obstacle_proximity pairs the cloth with the obstacle there) and
// `obstacle_v` the obstacle's velocity over the step (the relative velocity of friction).
std::vector<RepulsionPair> cloth_obstacle_pairs(const collision::ProximityBetween& prox, const MatX3& obstacle_x_end,
                                                const MatX3& obstacle_v, double friction);
std::vector<RepulsionPair> self_pairs(const std::vector<collision::ProximityPair>& prox, double friction);

}  // namespace loom::physics::response
