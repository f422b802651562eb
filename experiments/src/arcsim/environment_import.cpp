// ARCSim `disable`, gravity, wind, friction, `magic`, `morphs` (ARCSIM_FORMAT.md §6).
#include <cmath>

#include "import_context.hpp"

namespace loom::experiments::arcsim {

namespace {
const char* const module_names[] = {"proximity", "physics", "strainlimiting", "collision",
                                    "remeshing", "separation", "popfilter", "plasticity"};
}  // namespace

void read_disable(Object& top, Context& ctx) {
  if (!top.has("disable")) {
    top.mark("disable");
    return;
  }
  const core::json& d = top.raw("disable");
  if (d.is_string()) {
    ctx.log.warn("disable", "a bare string is ignored by ARCSim (it needs a list): nothing is disabled");
    return;
  }
  bool proximity = false, collision = false;
  for (const auto& [path, e] : top.array("disable")) {
    if (!e->is_string()) ctx.log.reject(path, "expected a module name, got " + core::json_type_name(*e));
    const std::string m = e->get<std::string>();
    bool known = false;
    for (const char* k : module_names) known = known || m == k;
    if (!known) {
      ctx.log.warn(path, "unknown module '" + m + "' is ignored (ARCSim matches names exactly)");
      continue;
    }
    if (m == "remeshing") ctx.remeshing_disabled = true;
    if (m == "strainlimiting") ctx.strain_limiting_disabled = true;
    if (m == "proximity") proximity = true;
    if (m == "collision") collision = true;
    if (m == "physics") ctx.log.unsupported(path, "disabling the dynamics (`disable`: \"physics\")");
    if (m == "separation") ctx.log.unsupported(path, "disabling the separation after remeshing (`disable`: \"separation\")");
    // popfilter and plasticity: Loom has neither, so disabling them changes nothing.
  }
  if (proximity && collision) {
    ctx.scene.collision.enabled = false;
  } else if (proximity || collision) {
    ctx.log.unsupported("disable", std::string("disabling ") + (proximity ? "repulsion (proximity)" : "collision response (collision)") +
                                       " alone: Loom switches both together (collision.enabled)");
  }
}

void read_environment(Object& top, Context& ctx) {
  Scene& s = ctx.scene;
  s.gravity = top.vector("gravity", 3, Eigen::Vector3d::Zero());
  Object w = top.object("wind");
  s.wind.density = w.real("density", defaults::wind_density);
  s.wind.velocity = w.vector("velocity", 3, Eigen::Vector3d::Zero());
  s.wind.drag = w.real("drag", 0.0);
  w.finish();
  s.collision.friction_cloth = top.real("friction", defaults::friction);
  s.collision.friction_obstacle = top.real("obs_friction", defaults::obs_friction);
  if (!top.array("morphs").empty()) ctx.log.unsupported("morphs", "morph targets (`morphs`)");

  Object m = top.object("magic");
  const bool fixed = m.boolean("fixed_high_res_mesh", false);
  s.integrator.handle_stiffness = m.real("handle_stiffness", defaults::handle_stiffness);
  const double ks = m.real("collision_stiffness", defaults::collision_stiffness);
  s.collision.repulsion_thickness = m.real("repulsion_thickness", defaults::repulsion_thickness);
  s.collision.projection_thickness = m.real("projection_thickness", defaults::projection_ratio * s.collision.repulsion_thickness);
  const double flip = m.real("edge_flip_threshold", defaults::edge_flip_threshold);
  const double rib = m.real("rib_stiffening", 1.0);
  const bool combine = m.boolean("combine_tensors", true);
  const bool creases = m.boolean("preserve_creases", false);
  for (const char* k : {"friction", "obs_friction"})
    if (m.has(k)) ctx.log.warn(m.key_path(k), std::string("ignored: ARCSim reads '") + k + "' at the top level only");
  m.finish({"friction", "obs_friction"});
  if (rib != 1.0) ctx.log.unsupported(m.key_path("rib_stiffening"), "rib stiffening other than 1 (`rib_stiffening`)");
  if (creases) ctx.log.unsupported(m.key_path("preserve_creases"), "initial folds as the rest shape (`preserve_creases`)");
  // ARCSim's penalty is collision_stiffness A δ³/(6h), δ = h - gap, acting within h =
  // repulsion_thickness, with A the pair's area; Loom's is k v³/(6d), v = d - gap, within
  // d = 2 h, with one k. The forces at contact (gap 0) agree for k = collision_stiffness A / 2;
  // A_ref is the cloth's finest vertex area.
  double a_ref = 0;
  for (double a : ctx.vertex_area) a_ref = std::max(a_ref, a);
  const double k = ks * a_ref / 2;
  if (ctx.options.apply_collision_stiffness) {
    s.collision.repulsion_stiffness = k;
  } else if (m.has("collision_stiffness")) {
    ctx.log.warn(m.key_path("collision_stiffness"),
                 "not applied: ARCSim's " + number(ks) + " N/m³ is a per-pair stiffness of about " + number(k) +
                     " N/m at size_min; Loom keeps collision.repulsion_stiffness " + number(s.collision.repulsion_stiffness) +
                     " N/m (--arcsim-collision-stiffness applies the converted value)");
  }
  for (ClothSpec& c : s.cloths) {
    c.remesh.edge_flip_threshold = flip;
    c.remesh.sizing.combine = combine ? remesh::Combine::Max : remesh::Combine::Sum;
    if (fixed) c.remesh.uniform_once = true;
  }
}

}  // namespace loom::experiments::arcsim
