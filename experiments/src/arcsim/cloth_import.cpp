// ARCSim `cloths[]`: mesh, transform, velocity, materials, remeshing (ARCSIM_FORMAT.md §2).
#include <cmath>
#include <limits>

#include "import_context.hpp"
#include "loom/core/obj_io.hpp"

namespace loom::experiments::arcsim {

namespace {
const double inf = std::numeric_limits<double>::infinity();

physics::Material read_material(Object m, Context& ctx) {
  physics::Material out;
  out.data = ctx.resolve(m.string("data"), m.key_path("data"));
  out.density_mult = m.real("density_mult", 1.0);
  out.stretching_mult = m.real("stretching_mult", 1.0);
  out.bending_mult = m.real("bending_mult", 1.0);
  out.thicken = m.real("thicken", 1.0);
  out.damping = m.real("damping", 0.0);
  const Eigen::VectorXd lim = m.vector("strain_limits", 2, Eigen::Vector2d(-inf, inf));
  if (!ctx.strain_limiting_disabled && (std::isfinite(lim[0]) || std::isfinite(lim[1]))) {
    // A missing bound is the loosest one Loom accepts (σ_min > 0 by definition of a stretch).
    out.strain_limits.enabled = true;
    out.strain_limits.min = std::isfinite(lim[0]) && lim[0] > 0 ? lim[0] : std::numeric_limits<double>::min();
    out.strain_limits.max = std::isfinite(lim[1]) ? lim[1] : std::numeric_limits<double>::max();
  }
  const double yield = m.real("yield_curv", inf);
  if (std::isfinite(yield)) ctx.log.unsupported(m.key_path("yield_curv"), "plasticity (`yield_curv`)");
  const double weakening = m.real("weakening", 0.0);
  if (weakening != 0.0 && !std::isfinite(yield))
    ctx.log.warn(m.key_path("weakening"), "has no effect without plasticity (yield_curv), as in ARCSim");
  m.finish();
  return out;
}

// Materials differ in anything that matters (files compared by resolved name).
bool same_material(const physics::Material& a, const physics::Material& b) {
  return a.data == b.data && a.density_mult == b.density_mult && a.stretching_mult == b.stretching_mult &&
         a.bending_mult == b.bending_mult && a.thicken == b.thicken && a.damping == b.damping &&
         a.strain_limits.enabled == b.strain_limits.enabled && a.strain_limits.min == b.strain_limits.min &&
         a.strain_limits.max == b.strain_limits.max;
}

void read_remeshing(Object r, ClothSpec& c, Context& ctx) {
  remesh::RemeshParams& p = c.remesh;
  remesh::SizingParams& z = p.sizing;
  const double angle = r.real("refine_angle", inf), compression = r.real("refine_compression", inf),
               velocity = r.real("refine_velocity", inf), aspect = r.real("aspect_min", -inf);
  const Eigen::VectorXd size = r.vector("size", 2, Eigen::Vector2d(-inf, inf));
  r.finish();
  p.enabled = !ctx.remeshing_disabled;
  // An absent refinement criterion is ARCSim's infinite threshold: the term vanishes.
  z.criteria.curvature_dihedral = z.criteria.curvature_normals = std::isfinite(angle);
  z.criteria.velocity = std::isfinite(velocity);
  if (std::isfinite(angle)) z.refine_angle = angle;
  if (std::isfinite(velocity)) z.refine_velocity = velocity;
  if (!p.enabled) return;
  // ARCSim's defaults for these give a degenerate metric (§2.4): require them.
  if (!std::isfinite(compression))
    ctx.log.reject(r.key_path("refine_compression"), "missing: with ARCSim's default (infinite) the compression "
                                                     "metric is NaN; give it, or disable remeshing");
  if (!std::isfinite(size[0]) || !std::isfinite(size[1]))
    ctx.log.reject(r.key_path("size"), "missing or infinite: ARCSim's default [-inf, inf] collapses the metric to 0; "
                                       "give [size_min, size_max] in metres");
  if (!std::isfinite(aspect))
    ctx.log.reject(r.key_path("aspect_min"), "missing: ARCSim's default (-inf) forces every metric eigenvalue to "
                                             "infinity; give it");
  z.refine_compression = compression;
  z.size_min = size[0];
  z.size_max = size[1];
  z.aspect_min = aspect;
}
}  // namespace

void read_cloths(Object& top, Context& ctx) {
  for (const auto& [path, e] : top.array("cloths")) {
    Object o(*e, path, ctx.log);
    ClothSpec c;
    c.obj_dialect = ObjDialect::Arcsim;
    c.mesh = ctx.resolve(o.string("mesh"), o.key_path("mesh"));
    c.transform = read_transform(o.object("transform"));
    c.uv_scale = c.transform.scale;  // ARCSim scales the rest shape with the world shape (§2.1)
    Object v = o.object("velocity");
    c.velocity = v.vector("linear", 3, Eigen::Vector3d::Zero());
    c.angular_velocity = v.vector("angular", 3, Eigen::Vector3d::Zero());
    c.velocity_origin = v.vector("origin", 3, Eigen::Vector3d::Zero());
    v.finish();
    c.preserve_boundary = true;  // §7.4: boundary nodes are never removed

    // The mesh's labels: node labels preserve nodes, labelled edges their ends, face labels pick
    // the material.
    core::ObjReadOptions opt;
    opt.dialect = core::ObjDialect::Arcsim;
    core::ObjExtras extras;
    const core::TriangleSoup soup = core::read_obj_soup(c.mesh, opt, &extras);
    for (std::size_t i = 0; i < extras.node_label.size(); ++i)
      if (extras.node_label[i] != 0) c.preserve_vertices.push_back(static_cast<int>(i));
    for (const auto& edge : extras.edges)
      if (edge.label != 0) c.preserve_vertices.insert(c.preserve_vertices.end(), {edge.a, edge.b});
    std::sort(c.preserve_vertices.begin(), c.preserve_vertices.end());
    c.preserve_vertices.erase(std::unique(c.preserve_vertices.begin(), c.preserve_vertices.end()), c.preserve_vertices.end());
    for (const auto& edge : extras.edges)
      if (edge.rest_angle != 0.0) {
        ctx.log.unsupported(o.key_path("mesh"), "rest dihedral angles (`ea` lines in " + c.mesh + ")");
        break;
      }
    if (extras.has_plastic_data) ctx.log.unsupported(o.key_path("mesh"), "plastic state (`ts`, `td`, `ed`, `ny` lines in " + c.mesh + ")");
    for (const auto& w : extras.warnings) ctx.log.warn(o.key_path("mesh"), w);

    std::vector<physics::Material> materials;
    for (const auto& [mpath, me] : o.array("materials")) materials.push_back(read_material(Object(*me, mpath, ctx.log), ctx));
    if (materials.empty()) ctx.log.reject(o.key_path("materials"), "a cloth needs at least one material");
    int max_label = 0;
    for (std::size_t f = 0; f < extras.face_label.size(); ++f) {
      const int l = extras.face_label[f];
      if (l < 0 || l >= static_cast<int>(materials.size()))
        ctx.log.reject(o.key_path("mesh"), c.mesh + ": face " + std::to_string(f) + " has label " + std::to_string(l) +
                                               " but the cloth has " + std::to_string(materials.size()) + " materials");
      max_label = std::max(max_label, l);
    }
    for (int l = 1; l <= max_label; ++l)
      if (!same_material(materials[l], materials[0])) {
        ctx.log.unsupported(o.key_path("materials"), "different materials on one cloth (face labels `tl`)");
        break;
      }
    if (materials.size() > 1 && max_label == 0)
      ctx.log.warn(o.key_path("materials"), "only material 0 is used: no face of " + c.mesh + " has another label");
    c.material = materials[0];

    read_remeshing(o.object("remeshing"), c, ctx);
    o.finish();
    double area = 0;
    for (const auto& t : soup.tris) {
      const Eigen::Vector2d a = soup.u[t[1]] - soup.u[t[0]], b = soup.u[t[2]] - soup.u[t[0]];
      area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x()) * c.uv_scale * c.uv_scale;
    }
    ctx.vertex_area.push_back(c.remesh.enabled ? std::sqrt(3.0) / 2.0 * c.remesh.sizing.size_min * c.remesh.sizing.size_min
                                               : area / static_cast<double>(soup.x.size()));
    ctx.scene.cloths.push_back(std::move(c));
  }
  if (ctx.scene.cloths.empty()) ctx.log.reject("cloths", "the scene has no cloth");
}

}  // namespace loom::experiments::arcsim
