#pragma once
// Several cloths as one set of flat arrays, for the collision stages that must see every cloth of
// a scene at once (impact zones and separation between different cloths, issue 14). Each cloth
// keeps its own State, implicit solve and remesher; a ClothGroup concatenates the arrays the
// collision response reads (x, x0, v, u, mass, pinned, faces) in cloth order, and scatters the
// response's moves back. CGAL-free.
#include <utility>
#include <vector>

#include "loom/physics/state.hpp"

namespace loom::physics {

struct ClothGroup {
  // The concatenation: cloth c's vertex i is row offset[c] + i, its face f is row
  // face_offset[c] + f (with vertex indices shifted by offset[c]). Only x, x0, v, u, mass,
  // pinned and faces are filled: the group is never stepped, only collided.
  State merged;
  std::vector<int> offset;       // cloths + 1 entries: first vertex row of each cloth, then the total
  std::vector<int> face_offset;  // cloths + 1 entries, the same for faces
  std::vector<int> cloth_of;     // per merged vertex, the cloth it belongs to

  int num_cloths() const { return static_cast<int>(offset.size()) - 1; }
  // (cloth, vertex index in that cloth) of a merged vertex row; (-1, -1) when out of range.
  std::pair<int, int> locate(int merged_vertex) const;
  // (cloth, face index in that cloth) of a merged face row; (-1, -1) when out of range.
  std::pair<int, int> locate_face(int merged_face) const;
};

// Concatenates the cloths (at least one) in order. Throws loom::Error when a state's arrays do
// not have one row per vertex.
ClothGroup group_cloths(const std::vector<const State*>& cloths);

// Copies the group's positions x and velocities v back into the cloths it was built from (the
// same states, in the same order; their vertex counts must be unchanged, else loom::Error).
void scatter_motion(const ClothGroup& group, const std::vector<State*>& cloths);

}  // namespace loom::physics
