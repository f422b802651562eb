// Mesh arrays from a triangle soup, hinges from a sorted edge map (reproducible order).
#include "loom/physics/soup_arrays.hpp"

#include <map>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

core::MeshArrays arrays_from_soup(const core::TriangleSoup& soup) {
  core::MeshArrays a;
  const int n = static_cast<int>(soup.x.size());
  const int m = static_cast<int>(soup.tris.size());
  a.x.resize(n, 3);
  a.u.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    a.x.row(i) = soup.x[i].transpose();
    a.u.row(i) = soup.u[i].transpose();
  }
  a.x0 = a.x;
  a.v = core::MatX3::Zero(n, 3);
  a.faces.resize(m, 3);
  // directed edge (i -> j) -> (face, opposite vertex)
  std::map<std::pair<int, int>, std::pair<int, int>> directed;
  for (int f = 0; f < m; ++f) {
    for (int k = 0; k < 3; ++k) {
      a.faces(f, k) = soup.tris[f][k];
      const int i = soup.tris[f][k], j = soup.tris[f][(k + 1) % 3], o = soup.tris[f][(k + 2) % 3];
      if (!directed.emplace(std::make_pair(i, j), std::make_pair(f, o)).second)
        throw MeshError("arrays_from_soup: edge " + std::to_string(i) + "-" + std::to_string(j) +
                        " is used twice in the same direction (face " + std::to_string(f) + ")");
    }
  }
  std::vector<Eigen::Vector4i> hinges;
  std::vector<Eigen::Vector2i> hinge_faces;
  a.boundary.assign(n, 0);
  for (const auto& [e, fa] : directed) {
    auto twin = directed.find({e.second, e.first});
    if (twin == directed.end()) {
      a.boundary[e.first] = a.boundary[e.second] = 1;
      continue;
    }
    if (e.first > e.second) continue;  // each interior edge once, from its smaller endpoint
    hinges.emplace_back(e.first, e.second, fa.second, twin->second.second);
    hinge_faces.emplace_back(fa.first, twin->second.first);
  }
  a.hinges.resize(static_cast<int>(hinges.size()), 4);
  a.hinge_faces.resize(static_cast<int>(hinges.size()), 2);
  for (std::size_t h = 0; h < hinges.size(); ++h) {
    a.hinges.row(h) = hinges[h].transpose();
    a.hinge_faces.row(h) = hinge_faces[h].transpose();
  }
  a.pinned.assign(n, 0);
  a.index.to_mesh.resize(n);
  a.index.to_dense.resize(n);
  for (int i = 0; i < n; ++i) a.index.to_mesh[i] = i, a.index.to_dense[i] = i;
  return a;
}

}  // namespace loom::physics
