#include "loom/core/sheet.hpp"

#include <cmath>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::core {

double sheet_face_count(const SheetSpec& s) { return 2.0 * s.nx * s.ny; }

TriangleSoup make_sheet(const SheetSpec& s) {
  if (!(s.width > 0) || !(s.height > 0) || !std::isfinite(s.width) || !std::isfinite(s.height))
    throw Error("sheet: width and height must be positive and finite (got " + num(s.width) + " x " +
                num(s.height) + ")");
  if (s.nx < 1 || s.ny < 1)
    throw Error("sheet: resolution must be at least 1 x 1 (got " + std::to_string(s.nx) + " x " +
                std::to_string(s.ny) + ")");
  // Before anything is allocated: nx = ny = 100000 would take gigabytes.
  if (sheet_face_count(s) > s.max_faces)
    throw Error("sheet: " + std::to_string(s.nx) + " x " + std::to_string(s.ny) + " cells make " +
                face_budget_exceeded(sheet_face_count(s), s.max_faces,
                                     "max_faces: loom sheet --max-faces N, scene key remesh.max_faces"));
  TriangleSoup soup;
  soup.source = "sheet " + std::to_string(s.nx) + "x" + std::to_string(s.ny);
  const int cols = s.nx + 1;
  for (int j = 0; j <= s.ny; ++j)
    for (int i = 0; i <= s.nx; ++i) {
      // Exact endpoints: the last row and column land exactly on width and height.
      double ux = (i == s.nx) ? s.width : s.width * i / s.nx;
      double uy = (j == s.ny) ? s.height : s.height * j / s.ny;
      soup.u.emplace_back(ux, uy);
      soup.x.emplace_back(ux, uy, 0.0);
    }
  auto in_hole = [&](const Eigen::Vector2d& c) {
    for (const auto& [lo, hi] : s.holes)
      if (c.x() > lo.x() && c.x() < hi.x() && c.y() > lo.y() && c.y() < hi.y()) return true;
    return false;
  };
  auto add = [&](int a, int b, int c) {
    Eigen::Vector2d centroid = (soup.u[a] + soup.u[b] + soup.u[c]) / 3.0;
    if (!in_hole(centroid)) soup.tris.push_back({a, b, c});
  };
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      int v00 = j * cols + i, v10 = v00 + 1, v01 = v00 + cols, v11 = v01 + 1;
      bool main_diagonal = s.pattern == DiagonalPattern::Uniform || ((i + j) % 2 == 0);
      if (main_diagonal) {  // diagonal v00-v11
        add(v00, v10, v11);
        add(v00, v11, v01);
      } else {  // diagonal v10-v01
        add(v00, v10, v01);
        add(v10, v11, v01);
      }
    }
  // Drop vertices that holes left without faces, renumbering the rest.
  if (!s.holes.empty()) {
    std::vector<int> remap(soup.x.size(), -1);
    for (const auto& t : soup.tris)
      for (int k : t) remap[k] = 0;
    TriangleSoup out;
    out.source = soup.source + " with holes";
    for (std::size_t i = 0; i < soup.x.size(); ++i)
      if (remap[i] == 0) {
        remap[i] = static_cast<int>(out.x.size());
        out.x.push_back(soup.x[i]);
        out.u.push_back(soup.u[i]);
      }
    for (auto t : soup.tris) out.tris.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
    return out;
  }
  return soup;
}

}  // namespace loom::core
