#pragma once
// Randomised operation sequences with the invariant checker after every operation
// (`loom fuzz`, and the randomized tests). CGAL-free header.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "loom/core/invariants.hpp"
#include "loom/core/soup.hpp"

namespace loom::core {
class ClothMesh;
}

namespace loom::remesh {

struct FuzzOptions {
  long ops = 1000;             // operations attempted (refused ones count)
  std::uint64_t seed = 1;      // std::mt19937_64 seed
  double aspect_min = 0.05;    // collapse aspect floor used while fuzzing (material space)
  double growth_limit = 3.0;   // above this × the initial face count, prefer collapses
  double shrink_limit = 0.5;   // below this × the initial face count, prefer splits
};

struct FuzzResult {
  bool ok = true;
  long op_index = -1;          // the operation after which an invariant broke
  std::string op;              // "split", "flip" or "collapse" (with the edge)
  std::vector<core::Violation> violations;
  long splits = 0, flips = 0, collapses = 0, refused = 0;
  std::map<std::string, long> refused_by;  // "collapse:low_aspect" -> count (ordered map)
  core::InvariantReport before, after;  // invariant reports of the first and last mesh
};

// Runs random splits, forced (legality-checked) flips and collapses on `mesh`, checking
// core::check_invariants against core::make_reference(initial mesh) after each operation.
// Stops at the first violation.
FuzzResult run_fuzz(core::ClothMesh& mesh, const FuzzOptions& opt);

// Named fuzz meshes: "sheet" (8x8 unit sheet), "hole" (with one hole), "holes" (two holes),
// "two-components" (two disjoint sheets). Throws loom::Error for another name.
core::TriangleSoup fuzz_mesh(const std::string& name);
std::vector<std::string> fuzz_mesh_names();

}  // namespace loom::remesh
