#pragma once
// Impacts (METHOD.md §5): continuous collision detection over every vertex-face and edge-edge
// pair whose swept boxes overlap, for a step x0 -> x1 given as flat arrays. The impacts are the
// input of the impact zones (built elsewhere). CGAL-free.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/ccd.hpp"

namespace loom::physics::collision {

struct Impact {
  enum class Kind { VertexFace, EdgeEdge } kind = Kind::VertexFace;
  // VF: the vertex then the face's corners; EE: edge a's ends then edge b's ends.
  std::array<int, 4> vertices{};
  // For impacts between two meshes: whether each vertex belongs to the second mesh (the
  // obstacle); all false within one mesh.
  std::array<bool, 4> second_mesh{};
  double toi = 1;  // conservative (never late) time of impact in [0, 1]
  // sum_k weights[k] x_k is the separation at the contact (VF 1, -(1-u-v), -u, -v;
  // EE 1-u, u, -(1-v), -v), with the contact parameters of the CCD.
  std::array<double, 4> weights{};
  Eigen::Vector3d normal;  // unit plane normal at toi (face normal, or edges' cross product)
  bool capped = false;     // reported because the CCD box budget ran out
};

// Impacts within one mesh (adjacent primitives skipped), sorted by (kind, vertices). With
// `active` (one flag per vertex), only pairs with at least one active vertex are tested: after a
// response has moved some vertices, the pairs of unmoved vertices have unchanged trajectories.
// With `group` (one entry per vertex: which cloth of several merged into one mesh it belongs to),
// only pairs of primitives of two different groups are tested (contact between cloths without
// self collisions); the pairs kept are those of the unfiltered search, in the same order.
std::vector<Impact> self_impacts(SweptMesh& mesh, const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1,
                                 const CcdParams& params = {}, const std::vector<std::uint8_t>* active = nullptr,
                                 const std::vector<int>* group = nullptr);
// Impacts between mesh a (x0 -> x1) and mesh b (y0 -> y1): a's vertices against b's faces, b's
// vertices against a's faces, a's edges against b's edges. `active` flags a's vertices as above.
std::vector<Impact> impacts_between(SweptMesh& a, const Eigen::MatrixXd& x0, const Eigen::MatrixXd& x1, SweptMesh& b,
                                    const Eigen::MatrixXd& y0, const Eigen::MatrixXd& y1, const CcdParams& params = {},
                                    const std::vector<std::uint8_t>* active = nullptr);

}  // namespace loom::physics::collision
