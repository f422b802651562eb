#pragma once
// Geometric nested-dissection elimination order for the implicit step's sparse Cholesky
// factorisation: the vertex set is split recursively at the median of the longer axis of its
// material-space (u) bounding box; the vertices of the first half that touch the second half
// (through a face or hinge) form the separator, eliminated after both halves. Deterministic
// (ties broken by vertex index). Cuts fill-in relative to AMD on cloth meshes (measured in
// bench/physics_step_bench.cpp).
#include <vector>

#include "loom/physics/state.hpp"

namespace loom::physics {

// The elimination order: order[k] = the k-th vertex to eliminate (a permutation of 0..n-1).
// Sets of at most `leaf_size` vertices are not split further.
std::vector<int> nested_dissection_order(const State& state, int leaf_size);

}  // namespace loom::physics
