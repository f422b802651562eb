#pragma once
// Cloth-obstacle proximity for one time step (METHOD.md §5), the input of the repulsion and
// friction terms of the implicit solve. Two choices make it hold against fast obstacles:
//  - Predictive: the cloth at its start-of-step positions is paired with the obstacle at its
//    end-of-step positions. The implicit step evaluates forces at the end of the step, and an
//    obstacle's motion is scripted, so its end position is known exactly; only the cloth's part
//    is linearised. An obstacle moving further in one step than the proximity distance is still
//    seen coming: the search reaches the proximity distance plus the obstacle's largest vertex
//    displacement over the step, and a cloth point the obstacle would pass gets a negative
//    separation (a deep violation) instead of no pair at all.
//  - One pair per cloth primitive, with the obstacle's outward normal (ObstacleSurface): each
//    cloth vertex with its nearest point on the obstacle (in a face, on an edge or at a corner;
//    every cloth vertex near the obstacle has one, with no gap above edges); each cloth face
//    with the nearest obstacle vertex projecting into its interior, and each cloth edge with the
//    nearest obstacle edge whose closest points are interior to both (sharp obstacle features
//    poking into coarse cloth between its vertices). Counting every primitive
//    pair within reach instead (tens per cloth vertex on a finely tessellated obstacle) multiplies
//    the contact stiffness and its friction by that count and spreads their normals, which stiffens
//    the contact tangentially and holds the cloth on the obstacle.
// The normals are the obstacle's, never the cloth's: for a cloth vertex, the outward normal of
// the nearest obstacle feature (face, edge or vertex normal), or, when the vertex lies outside
// that feature and off its face, the direction from the obstacle point to the vertex; for a
// cloth edge, the obstacle edge's normal; for a cloth face, the obstacle vertex's normal
// (negated, as the pair's separation runs from the cloth to the obstacle). A penalty acts in the
// implicit solve with a stiffness far above the cloth's inertia, so a normal tilted against the
// obstacle surface (a cloth face's, in a wrinkle) would resist sliding over it like friction. The
// pair's `weights` and `vertices` follow ProximityBetween's conventions (a: the cloth, b: the
// obstacle), and n · Σ w x is the signed separation (negative behind the obstacle surface).
// CGAL-free.
#include <Eigen/Core>

#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/obstacle_surface.hpp"
#include "loom/physics/collision/proximity.hpp"

namespace loom::physics::collision {

// `cloth`: the cloth's swept mesh, `x` its positions (n x 3); `obstacle` and `surface`: the
// obstacle's swept mesh and surface, `ox` its end-of-step positions (surface already updated to
// them). Pairs whose unsigned distance is below `reach` are kept (reach >= distance: the
// proximity distance plus the obstacle's displacement over the step). Sorted by primitive.
ProximityBetween obstacle_proximity(SweptMesh& cloth, const Eigen::MatrixXd& x, SweptMesh& obstacle,
                                    const ObstacleSurface& surface, const Eigen::MatrixXd& ox, double reach);

}  // namespace loom::physics::collision
