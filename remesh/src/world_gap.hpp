#pragma once
// The world-shape change of an operation that replaces a vertex's star (a collapse, a
// relocation), measured at the same material point, and the strain of a triangle. Private to
// remesh/src; no CGAL.
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace loom::remesh {

struct StarPoint {
  Eigen::Vector2d u;  // material point
  Eigen::Vector3d x;  // world position
};

struct StarTriangle {
  StarPoint p[3];
};

// Two piecewise-linear maps u -> x over the same material region: the old star, made of the
// triangles (old_centre, w, w') over a link, and its replacement `next`, whose triangles join
// new_centre to the same link. They agree on the link; they can differ most at the vertices of
// the two triangulations' common refinement: old_centre's material point (the new map there,
// from the triangle of `next` that holds it, the most inside one when rounding leaves it on an
// edge) and every crossing of an old spoke (old_centre, w) with a new spoke (new_centre, w'),
// w != w', w and w' in `link` (where both maps are linear along the spokes, so exact). Returns
// the largest distance between the two maps at those points (m). The caller makes sure the new
// map agrees with the old one at new_centre's material point (a collapse: new_centre is on the
// link; a relocation: its position is the old map's there), and leaves out of `link` any vertex
// whose spoke cannot cross a new one (a collapse's v1).
double star_replacement_gap(const StarPoint& old_centre, const StarPoint& new_centre,
                            const std::vector<StarPoint>& link, const std::vector<StarTriangle>& next);

// The smallest and largest principal stretch of a triangle: the singular values of the
// deformation gradient F = Dx Du^-1 (world against material). NaN for a degenerate material
// triangle, so that a comparison with it fails.
std::pair<double, double> principal_stretches(const StarPoint (&p)[3]);

}  // namespace loom::remesh
