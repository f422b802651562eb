#pragma once
// Rectangular sheet generator. CGAL-free header.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "loom/core/face_budget.hpp"
#include "loom/core/soup.hpp"

namespace loom::core {

enum class DiagonalPattern { Uniform, Alternating };

struct SheetSpec {
  double width = 1.0;   // material extent along u_x (m)
  double height = 1.0;  // material extent along u_y (m)
  int nx = 10;          // cells along u_x (>= 1)
  int ny = 10;          // cells along u_y (>= 1)
  DiagonalPattern pattern = DiagonalPattern::Alternating;
  // Faces whose centroid lies inside one of these material-space boxes (min, max) are removed.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> holes;
  // make_sheet refuses a sheet of more triangles than this (2 nx ny, holes not subtracted):
  // `loom sheet --max-faces`, the scene key cloths[i].remesh.max_faces.
  int max_faces = default_max_faces;
};

// Triangles of the sheet before holes are cut: 2 nx ny (a double: nx ny can overflow int).
double sheet_face_count(const SheetSpec& spec);

// The sheet lies in the world plane z = 0 with x = (u_x, u_y, 0). Throws loom::Error for
// non-positive or non-finite sizes, counts below 1, and more than max_faces triangles (checked
// before anything is allocated).
TriangleSoup make_sheet(const SheetSpec& spec);

}  // namespace loom::core
