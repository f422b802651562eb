#include "loom/physics/response/repulsion.hpp"

#include <algorithm>
#include <cmath>

namespace loom::physics::response {

namespace {
// s = n · Σ_k w_k x_k + fixed (the pair's separation along n), with the obstacle part given.
double separation(const RepulsionPair& p, const MatX3& x, double fixed) {
  double s = fixed;
  for (int k = 0; k < 4; ++k)
    if (p.cloth[k] >= 0) s += p.w[k] * p.n.dot(x.row(p.cloth[k]).transpose());
  return s;
}
// The penalty's force magnitude k v²/(2d) at separation s, v = max(d - s, 0).
double penalty_force(double s, double k, double d) {
  const double v = std::max(d - s, 0.0);
  return k * v * v / (2 * d);
}
}  // namespace

double repulsion_normal_force(const RepulsionPair& p, const MatX3& x, double k, double d) {
  return penalty_force(separation(p, x, p.fixed), k, d);
}

// METHOD.md §5: E = k v³/(6d), v = max(d - s, 0).
double repulsion_energy(const RepulsionPair& p, const MatX3& x, double k, double d, Eigen::VectorXd* force,
                        Eigen::Matrix<double, 12, 12>* hessian) {
  const double v = std::max(d - separation(p, x, p.fixed), 0.0);
  if (hessian) hessian->setZero();
  if (v <= 0.0) return 0.0;
  const double dEdv = k * v * v / (2 * d);  // = normal force magnitude
  if (force)
    for (int a = 0; a < 4; ++a)
      if (p.cloth[a] >= 0) force->segment<3>(3 * p.cloth[a]) += dEdv * p.w[a] * p.n;  // -∇E, ∂v/∂x = -w n
  if (hessian) {
    const double c = k * v / d;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        if (p.cloth[a] >= 0 && p.cloth[b] >= 0)
          hessian->block<3, 3>(3 * a, 3 * b) = c * p.w[a] * p.w[b] * (p.n * p.n.transpose());
  }
  return k * v * v * v / (6 * d);
}

double friction_coefficient(const RepulsionPair& p, const MatX3& x, const State& s, double k, double d, double dt,
                            double min_slip_speed) {
  if (p.friction <= 0) return 0.0;
  const double fn = penalty_force(separation(p, x, p.fixed), k, d);
  if (fn <= 0) return 0.0;
  Eigen::Vector3d vrel = p.fixed_velocity;  // obstacle participants enter with their weights
  double inv_meff = 0;
  for (int a = 0; a < 4; ++a) {
    if (p.cloth[a] < 0) continue;
    vrel += p.w[a] * s.v.row(p.cloth[a]).transpose();
    if (!s.pinned[p.cloth[a]] && s.mass[p.cloth[a]] > 0) inv_meff += p.w[a] * p.w[a] / s.mass[p.cloth[a]];
  }
  if (inv_meff <= 0) return 0.0;
  Eigen::Vector3d vt = vrel - p.n * p.n.dot(vrel);
  const double slip = std::max(vt.norm(), min_slip_speed);
  return std::min(p.friction * fn / slip, 1.0 / (inv_meff * dt));
}

std::vector<RepulsionPair> self_pairs(const std::vector<collision::ProximityPair>& prox, double friction) {
  std::vector<RepulsionPair> out;
  out.reserve(prox.size());
  for (const auto& q : prox) {
    RepulsionPair p;
    p.cloth = q.vertices;
    p.w = q.weights;
    p.n = q.normal;
    p.friction = friction;
    p.self = true;
    out.push_back(p);
  }
  return out;
}

std::vector<RepulsionPair> cloth_obstacle_pairs(const collision::ProximityBetween& prox, const MatX3& ox_end,
                                                const MatX3& ov, double friction) {
  std::vector<RepulsionPair> out;
  // Participants: which of the four vertices are cloth (true) in each list's convention.
  auto add = [&](const std::vector<collision::ProximityPair>& list, std::array<bool, 4> is_cloth) {
    for (const auto& q : list) {
      RepulsionPair p;
      p.w = q.weights;
      p.n = q.normal;
      p.friction = friction;
      for (int k = 0; k < 4; ++k) {
        if (is_cloth[k]) {
          p.cloth[k] = q.vertices[k];
        } else {
          p.fixed += q.weights[k] * q.normal.dot(ox_end.row(q.vertices[k]).transpose());
          p.fixed_velocity += q.weights[k] * ov.row(q.vertices[k]).transpose();
        }
      }
      out.push_back(p);
    }
  };
  add(prox.a_vertex_b_face, {true, false, false, false});   // cloth vertex, obstacle face
  add(prox.b_vertex_a_face, {false, true, true, true});     // obstacle vertex, cloth face
  add(prox.edge_edge, {true, true, false, false});          // cloth edge, obstacle edge
  return out;
}

}  // namespace loom::physics::response
