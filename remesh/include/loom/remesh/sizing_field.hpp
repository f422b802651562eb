#pragma once
// The sizing field on a cloth mesh (METHOD.md §2): per-face criterion tensors, their
// combination and clamping, and area-weighted vertex tensors. CGAL-free header.
#include <vector>

#include "loom/remesh/obstacle_query.hpp"
#include "loom/remesh/params.hpp"
#include "loom/remesh/sizing_tensors.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::remesh {

// What the sizing field sees of the world besides the cloth.
struct SizingContext {
  std::vector<const ObstacleQuery*> obstacles;  // not owned
  double repulsion_thickness = 0.005;           // m, the physics proximity thickness
};

// The unclamped criterion tensors of one face (m^-2); zero for a switched-off criterion.
struct FaceSizingComponents {
  Tensor2 curvature_dihedral = Tensor2::Zero();
  Tensor2 curvature_normals = Tensor2::Zero();
  Tensor2 compression = Tensor2::Zero();
  Tensor2 velocity = Tensor2::Zero();
  Tensor2 obstacle = Tensor2::Zero();
  std::vector<Tensor2> enabled(const SizingCriteria& c) const;
};

// Components for every face, indexed by the face's raw index (removed faces hold zeros).
std::vector<FaceSizingComponents> face_sizing_components(const core::ClothMesh& mesh, const SizingParams& p,
                                                         const SizingContext& ctx = {});
// Which criterion asks for the finest size, as shares of the material area (sum 1): per face,
// the criterion whose tensor has the largest eigenvalue, or `none` when every criterion asks for
// less than size_max; `at_size_min` is the share whose combined tensor was clamped at size_min.
// Ablation studies read it to see what drives refinement.
struct SizingStats {
  double curvature_dihedral = 0, curvature_normals = 0, compression = 0, velocity = 0, obstacle = 0, none = 0;
  double at_size_min = 0;
};

// Combines (tensor max or sum) and clamps the components of every face into face_sizing, then
// sets every vertex's sizing to the area-weighted mean of its faces' tensors. Throws RemeshError
// naming the face and criterion when a tensor is not finite.
void compute_sizing(core::ClothMesh& mesh, const SizingParams& p, const SizingContext& ctx = {},
                    SizingStats* stats = nullptr);
// Vertex sizing = material-area-weighted mean of the incident face tensors; on a seam
// (core::ClothMesh), then seam_sizing_max.
void compute_vertex_sizing(core::ClothMesh& mesh);
// Makes the sizing field continuous across seams: each vertex on a sewn edge takes the tensor
// maximum (combine "max", sizing_tensors.hpp) of its own tensor and its partners' across the
// sewn edges at it, each mapped into its panel's material frame by the rotation R that takes
// the sewn edge's direction in this panel to the same world direction in the other
// (M' = Rᵀ M R). Both sides of a seam then ask for the finer of the two sizes. Uses the tensors
// as they were before the call (the result does not depend on the order).
void seam_sizing_max(core::ClothMesh& mesh);

}  // namespace loom::remesh
