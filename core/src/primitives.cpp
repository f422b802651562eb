#include "loom/core/primitives.hpp"

#include <cmath>

#include "loom/core/face_budget.hpp"
#include "loom/core/format.hpp"

#include <cmath>

#include "loom/core/errors.hpp"

namespace loom::core {

TriangleSoup make_sphere(double radius, int rings, int segments, long max_faces) {
  if (!(radius > 0) || !std::isfinite(radius) || rings < 2 || segments < 3)
    throw Error("sphere: need a finite radius > 0, rings >= 2, segments >= 3 (got radius " + num(radius) + ", " +
                std::to_string(rings) + " rings, " + std::to_string(segments) + " segments)");
  const double faces = 2.0 * segments * (rings - 1);  // checked before anything is allocated
  if (faces > static_cast<double>(max_faces))
    throw Error("sphere: " + std::to_string(rings) + " rings x " + std::to_string(segments) + " segments make " +
                face_budget_exceeded(faces, max_faces, "loom primitive --max-faces N"));
  TriangleSoup s;
  s.source = "sphere";
  s.x.emplace_back(0, 0, radius);  // north pole
  for (int i = 1; i < rings; ++i) {
    double th = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      double ph = 2 * M_PI * j / segments;
      s.x.emplace_back(radius * std::sin(th) * std::cos(ph), radius * std::sin(th) * std::sin(ph), radius * std::cos(th));
    }
  }
  s.x.emplace_back(0, 0, -radius);  // south pole
  const int south = static_cast<int>(s.x.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) s.tris.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i < rings - 1; ++i)
    for (int j = 0; j < segments; ++j) {
      s.tris.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      s.tris.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) s.tris.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  return s;
}

TriangleSoup make_box(const Eigen::Vector3d& e) {
  if (!(e.minCoeff() > 0)) throw Error("box: extents must be positive");
  TriangleSoup s;
  s.source = "box";
  Eigen::Vector3d h = e / 2;
  for (int i = 0; i < 8; ++i)
    s.x.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Each side as a quad (a, b, c, d) counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    s.tris.push_back({q[0], q[1], q[2]});
    s.tris.push_back({q[0], q[2], q[3]});
  }
  return s;
}

}  // namespace loom::core
