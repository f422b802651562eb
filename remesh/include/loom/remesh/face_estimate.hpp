#pragma once
// How many triangles a remesh will make, known before it starts (remesh.max_faces). The remesher
// leaves every edge with a metric size in about [1/2, 1] (split above 1, collapse while the new
// edges stay below 1 - α), so each output triangle covers about the same metric area, and the
// count is the size field's metric area  A_M = ∫ sqrt(det M(u)) du  over the material domain
// divided by that area. CGAL-free header.
#include "loom/remesh/size_spec.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::remesh {

// Mean metric area of one triangle of a remeshed mesh: √3/4 L² for the equilateral triangle of
// metric edge length L = remeshed_edge_length. L is measured, not derived: remeshing squares,
// a sheet with a hole, a 3 m sheet, coarsening, anisotropic (5:1, 10:1) and graded fields leaves
// 0.14-0.21 of metric area per triangle (tests/remesh/face_estimate_test.cpp prints them), so
// L ≈ 0.63 (area 0.172), between the collapse window's 1/2 and the split bound 1; the estimate
// is then within 0.82-1.22 of the count.
inline constexpr double remeshed_edge_length = 0.63;
inline constexpr double remeshed_triangle_metric_area = 0.4330127018922193 * remeshed_edge_length * remeshed_edge_length;

// Accuracy and cost of the quadrature of an analytic field over the mesh's faces: each face is
// sampled at its corners and centroid and split in four where the samples differ.
struct FaceEstimateOptions {
  double relative_variation = 0.1;  // accept a piece when its samples differ by less than this
  double min_faces = 0.5;           // ... or when it holds fewer estimated triangles than this
  int max_depth = 24;               // subdivision levels of one face (4^-24 of its area)
  long max_evaluations = 8'000'000; // field evaluations in all (on top of 4 per face); then the
                                    // pieces left take their sample mean (an overestimate near
                                    // a peak of the field, so a refusal errs on the safe side)
};

struct FaceEstimate {
  double metric_area = 0;  // A_M = ∫ sqrt(det M) du over the material domain (dimensionless)
  double faces = 0;        // A_M / remeshed_triangle_metric_area
};

// For static remeshing to an analytic field: adaptive quadrature of sqrt(det metric(u)) over
// every face. Throws RemeshError naming the face when its material area is not finite (material
// coordinates that overflow, e.g. vt near 1e300) or the field there is not finite, and when the
// total overflows.
FaceEstimate estimate_faces(const core::ClothMesh& mesh, const MetricField& metric,
                            const FaceEstimateOptions& options = {});
// For dynamic remeshing: from the face sizing tensors compute_sizing set (constant per face).
// Throws RemeshError like the above.
FaceEstimate estimate_faces(const core::ClothMesh& mesh);
// Throws RemeshError when the estimate exceeds max_faces: the message gives the estimate, the
// metric area, the limit and the parameter that raises it.
void check_face_budget(const FaceEstimate& estimate, int max_faces);

}  // namespace loom::remesh
