#include "loom/physics/cloth_group.hpp"

#include <algorithm>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

namespace {
std::pair<int, int> locate_in(const std::vector<int>& offset, int row) {
  if (offset.empty() || row < 0 || row >= offset.back()) return {-1, -1};
  const int c = static_cast<int>(std::upper_bound(offset.begin(), offset.end(), row) - offset.begin()) - 1;
  return {c, row - offset[c]};
}
}  // namespace

std::pair<int, int> ClothGroup::locate(int merged_vertex) const { return locate_in(offset, merged_vertex); }
std::pair<int, int> ClothGroup::locate_face(int merged_face) const { return locate_in(face_offset, merged_face); }

ClothGroup group_cloths(const std::vector<const State*>& cloths) {
  if (cloths.empty()) throw Error("group_cloths: no cloth");
  ClothGroup g;
  g.offset.push_back(0);
  g.face_offset.push_back(0);
  for (std::size_t c = 0; c < cloths.size(); ++c) {
    const State& s = *cloths[c];
    const int n = s.num_vertices();
    if (s.x0.rows() != n || s.v.rows() != n || s.u.rows() != n || s.mass.size() != n ||
        static_cast<int>(s.pinned.size()) != n)
      throw Error("group_cloths: cloth " + std::to_string(c) + " does not have one row of x0, v, u, mass and "
                  "pinned per vertex (" + std::to_string(n) + ")");
    g.offset.push_back(g.offset.back() + n);
    g.face_offset.push_back(g.face_offset.back() + s.num_faces());
  }
  const int n = g.offset.back(), m = g.face_offset.back();
  State& out = g.merged;
  out.x.resize(n, 3);
  out.x0.resize(n, 3);
  out.v.resize(n, 3);
  out.u.resize(n, 2);
  out.mass.resize(n);
  out.pinned.resize(n);
  out.faces.resize(m, 3);
  g.cloth_of.resize(n);
  for (std::size_t c = 0; c < cloths.size(); ++c) {
    const State& s = *cloths[c];
    const int o = g.offset[c], k = s.num_vertices();
    out.x.middleRows(o, k) = s.x;
    out.x0.middleRows(o, k) = s.x0;
    out.v.middleRows(o, k) = s.v;
    out.u.middleRows(o, k) = s.u;
    out.mass.segment(o, k) = s.mass;
    std::copy(s.pinned.begin(), s.pinned.end(), out.pinned.begin() + o);
    std::fill(g.cloth_of.begin() + o, g.cloth_of.begin() + o + k, static_cast<int>(c));
    out.faces.middleRows(g.face_offset[c], s.num_faces()) = (s.faces.array() + o).matrix();
  }
  bool seams = false;
  for (const State* s : cloths) seams |= s->face_u.rows() > 0;
  if (seams) {  // every face's corners, from u where a cloth has no seams
    out.face_u.resize(m, 6);
    for (std::size_t c = 0; c < cloths.size(); ++c)
      for (int f = 0; f < cloths[c]->num_faces(); ++f)
        for (int k = 0; k < 3; ++k) out.face_u.block<1, 2>(g.face_offset[c] + f, 2 * k) = corner_u(*cloths[c], f, k).transpose();
  }
  return g;
}

void scatter_motion(const ClothGroup& group, const std::vector<State*>& cloths) {
  if (static_cast<int>(cloths.size()) != group.num_cloths())
    throw Error("scatter_motion: " + std::to_string(cloths.size()) + " cloths for a group of " +
                std::to_string(group.num_cloths()));
  for (std::size_t c = 0; c < cloths.size(); ++c) {
    State& s = *cloths[c];
    const int o = group.offset[c], k = group.offset[c + 1] - o;
    if (s.num_vertices() != k)
      throw Error("scatter_motion: cloth " + std::to_string(c) + " has " + std::to_string(s.num_vertices()) +
                  " vertices, the group " + std::to_string(k));
    s.x = group.merged.x.middleRows(o, k);
    s.v = group.merged.v.middleRows(o, k);
  }
}

}  // namespace loom::physics
