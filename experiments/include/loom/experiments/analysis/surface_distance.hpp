#pragma once
// Distances between two triangle surfaces A and B in world space (the continuous surfaces, not
// their vertices): the directed and symmetric Hausdorff distance, found by branch and bound over
// A's triangles on exact point-triangle distances, and the area-weighted mean distance by a fixed
// quadrature. CGAL-free; every traversal order is fixed, so results are reproducible.
//
// Hausdorff A -> B = max over p in A of d(p, B). Per triangle T of A (and its pieces):
//   lower bound L(T) = max over its corners v of d(v, B), a value attained on A;
//   upper bound U(T) = min over candidate triangles t of B of max_i d(v_i, t), valid because
//   d(., t) is convex, so its maximum over T is at a corner; the candidates are the triangles of B
//   nearest to T's corners. A piece is cut into four (edge midpoints) while U - L > tolerance and
//   U > the best lower bound so far + tolerance, largest U first.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace loom::experiments::analysis {

// A triangle surface: n x 3 world positions (m) and m x 3 vertex indices. `name` (a file, "A")
// is what error messages call it.
struct TriangleSurface {
  Eigen::MatrixXd x;
  Eigen::MatrixXi faces;
  std::string name;
};

// Throws loom::Error naming the surface and the element for: no vertex or no face, a position
// matrix that is not n x 3 or a face matrix that is not m x 3, a non-finite coordinate, a face
// index outside [0, n).
void check_surface(const TriangleSurface& s);

// The point of triangle (a, b, c) closest to p (every Voronoi region: inside, edge, corner;
// a triangle of zero area is treated as its three edges).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);
double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

// A bounding-box hierarchy over the triangles of a surface for nearest-triangle queries
// (median splits on the longest axis of the triangle centroids; leaves of at most
// `leaf_size` triangles; children visited nearer box first).
class TriangleTree {
 public:
  struct Nearest {
    double distance = 0;  // m; infinity when nothing lies within the bound
    int face = -1;        // the nearest triangle (the lowest index among equally near ones)
  };
  static constexpr int leaf_size = 4;
  // Checks the surface (check_surface) and keeps a reference to it: it must outlive the tree.
  explicit TriangleTree(const TriangleSurface& s);
  // The nearest triangle to p among those closer than `bound` (m); `hint`, a triangle likely to be
  // near (or -1), only tightens the bound and never changes the answer.
  Nearest nearest(const Eigen::Vector3d& p, double bound, int hint = -1) const;
  double distance_to_face(const Eigen::Vector3d& p, int face) const;
  const TriangleSurface& surface() const { return s_; }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // leaf: faces order_[begin, end)
  };
  int build(int begin, int end, const std::vector<Eigen::Vector3d>& centroids);
  const TriangleSurface& s_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Eigen::Vector3d> face_lo_, face_hi_;  // per face: its bounding box
};

struct DistanceParams {
  // Absolute tolerance of the Hausdorff distance (m); 0 or less: relative_tolerance times the
  // diagonal of the bounding box of A and B together.
  double tolerance = 0.0;
  double relative_tolerance = 1e-6;
  // Cap on the pieces cut into four per directed Hausdorff distance: max_subdivisions, or when
  // that is 0, subdivisions_per_face times A's face count (at least min_subdivisions). When the
  // cap is reached the result is still bracketed (value <= true <= upper_bound) and `capped`
  // says so. (Two bumpy 5k-face sheets of different tessellation need about 8 per face.)
  long max_subdivisions = 0;
  long subdivisions_per_face = 32;
  long min_subdivisions = 100000;
  // Mean distance quadrature: each triangle of A is cut into 4^mean_level equal triangles
  // (repeated midpoint subdivision) and d(., B) taken at their centroids, weighted by area.
  int mean_level = 2;
};

struct DirectedHausdorff {
  double value = 0;        // max of d(p, B) over the points examined: attained, <= the true value
  double upper_bound = 0;  // certified: the true value <= upper_bound (<= value + tolerance unless capped)
  int face = -1;           // the face of A where `value` is attained
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // that point of A
  long subdivisions = 0;   // pieces cut into four
  bool capped = false;     // max_subdivisions stopped the search
  double tolerance = 0;    // the absolute tolerance used (m)
};

// The Hausdorff distance from A to B (max over A of the distance to B). Both surfaces are
// checked (check_surface).
DirectedHausdorff directed_hausdorff(const TriangleSurface& a, const TriangleSurface& b,
                                     const DistanceParams& params = {});
// The same on a tree over B already built (several queries against one B).
DirectedHausdorff directed_hausdorff(const TriangleSurface& a, const TriangleTree& b,
                                     const DistanceParams& params = {});
// max over the corners of A's faces of d(v, B): a lower bound of the directed Hausdorff distance.
double vertex_hausdorff(const TriangleSurface& a, const TriangleTree& b);
// The area-weighted mean over A of d(p, B) by the quadrature of DistanceParams::mean_level (an
// unweighted mean over the quadrature points when A has no area at all).
double directed_mean_distance(const TriangleSurface& a, const TriangleTree& b, const DistanceParams& params = {});

struct SurfaceDistance {
  DirectedHausdorff a_to_b, b_to_a;
  double hausdorff = 0;        // max of the two directed values
  double hausdorff_upper = 0;  // max of the two certified upper bounds
  double mean_a_to_b = 0, mean_b_to_a = 0;
  double mean = 0;             // (mean_a_to_b + mean_b_to_a) / 2
};

// Both directions. Throws loom::Error (check_surface) for degenerate input.
SurfaceDistance surface_distance(const TriangleSurface& a, const TriangleSurface& b, const DistanceParams& params = {});

}  // namespace loom::experiments::analysis
