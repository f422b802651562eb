// Physics parameters are header-only field lists (params.hpp); this unit checks that each list
// instantiates, so a broken field declaration fails the library build.
#include "loom/physics/params.hpp"

template void loom::core::read_params<loom::physics::Material>(const loom::core::json&, loom::physics::Material&, const std::string&);
template loom::core::json loom::core::params_to_json<loom::physics::Material>(const loom::physics::Material&);
template loom::core::json loom::core::params_to_json<loom::physics::CollisionParams>(const loom::physics::CollisionParams&);
