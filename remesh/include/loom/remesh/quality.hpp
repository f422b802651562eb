#pragma once
// Mesh quality (METHOD.md §8): triangle and edge counts, metric edge sizes, minimum angle and
// aspect ratio 12√3A/P² in material, world and metric space. The metric is the mesh's vertex
// sizing tensors (a face uses the mean of its three, an edge the mean of its two). CGAL-free.
#include <array>
#include <cstddef>
#include <vector>

#include "loom/core/params_io.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::remesh {

struct Percentiles {
  double min = 0, p1 = 0, p5 = 0, p50 = 0;
};

struct SpaceQuality {
  Percentiles min_angle_deg;  // per-triangle minimum angle, degrees
  Percentiles aspect;         // per-triangle 12√3A/P² (1 equilateral, 0 degenerate)
};

struct EdgeSizeStats {
  double share_le_1 = 0;         // fraction of edges with metric size <= 1
  double share_in_half_one = 0;  // fraction in [0.5, 1]
  double share_in_sqrt2 = 0;     // fraction in [1/√2, √2]
  double max = 0;
  Percentiles size;              // percentiles of the edge sizes themselves
};

struct QualityReport {
  std::size_t triangles = 0, edges = 0, vertices = 0;
  SpaceQuality material, world, metric;
  // The smallest metric angle of any triangle at a corner that the boundary does not force: the
  // angle at a boundary vertex with a single triangle is the boundary's own angle there (a
  // corner of the square under a sheared metric measures 2 atan(hy/hx) at 45°), which no
  // remesher can raise, so it is left out here (and only here).
  double metric_min_angle_unforced_deg = 0;
  EdgeSizeStats edge_size;
};

QualityReport measure_quality(const core::ClothMesh& mesh);
// {"triangles", "edges", "vertices", "material": {...}, "world": {...},
//  "metric": {"min_angle_deg", "aspect", "edge_size": {share_le_1, share_in_half_one,
//  share_in_sqrt2, max, ...}}}; every percentile object has min, p1, p5, p50; the metric's
//  min_angle_deg also has min_unforced.
core::json quality_to_json(const QualityReport& q);

// Per-triangle minimum angle (degrees) in the metric, in face order (the values whose
// percentiles QualityReport::metric holds), for histograms.
std::vector<double> metric_min_angles_deg(const core::ClothMesh& mesh);

// Minimum angle (degrees) and aspect 12√3A/P² of one triangle from its squared side lengths and
// its area (used by the measures above and by study plots reading frames back).
void triangle_quality(const std::array<double, 3>& l2, double area, double& min_angle, double& aspect);

// Percentiles of a sample (nearest rank on the sorted sample; zeros when empty).
Percentiles percentiles(std::vector<double> values);

}  // namespace loom::remesh
