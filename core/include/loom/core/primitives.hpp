#pragma once
// Closed triangle meshes for obstacles (no material coordinates): a UV sphere and a box, outward
// facing (counter-clockwise seen from outside). CGAL-free header.
#include "loom/core/face_budget.hpp"
#include "loom/core/soup.hpp"

namespace loom::core {

// Sphere of `radius` centred at the origin: `rings` latitude bands (>= 2), `segments` longitude
// sectors (>= 3).
TriangleSoup make_sphere(double radius, int rings, int segments, long max_faces = default_max_faces);

// Axis-aligned box centred at the origin with the given full extents, two triangles per side.
TriangleSoup make_box(const Eigen::Vector3d& extents);

}  // namespace loom::core
