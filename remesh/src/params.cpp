// Remeshing parameters are header-only field lists (params.hpp); this unit checks that the list
// instantiates for every visitor, so a broken field declaration fails the library build.
#include "loom/remesh/params.hpp"

template void loom::core::read_params<loom::remesh::RemeshParams>(const loom::core::json&, loom::remesh::RemeshParams&, const std::string&);
template loom::core::json loom::core::params_to_json<loom::remesh::RemeshParams>(const loom::remesh::RemeshParams&);
