// Scene cloths -> ClothMesh (one of the few CGAL translation units of experiments).
#include "loom/experiments/sim/scene_mesh.hpp"

#include <algorithm>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/face_budget.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/sheet.hpp"
#include "loom/core/soup.hpp"
#include "loom/experiments/sim/motion.hpp"

namespace loom::experiments {

void ClothMeshDeleter::operator()(core::ClothMesh* m) const { delete m; }

void set_handle_vertex(core::ClothMesh& mesh, int vertex, bool pinned, bool preserved) {
  const core::VertexId v(static_cast<core::Mesh::size_type>(vertex));
  mesh.set_pinned(v, pinned);
  mesh.set_preserved(v, preserved);
}

namespace {

core::SheetSpec sheet_spec(const ClothSpec& c) {
  core::SheetSpec spec;
  spec.width = c.sheet.width;
  spec.height = c.sheet.height;
  spec.nx = c.sheet.nx;
  spec.ny = c.sheet.ny;
  spec.pattern = c.sheet.pattern;
  spec.max_faces = c.remesh.max_faces;
  for (const auto& h : c.sheet.holes) spec.holes.emplace_back(h.min, h.max);
  return spec;
}

}  // namespace

void check_cloth_size(const ClothSpec& c, const std::string& key_path) {
  if (!c.mesh.empty()) return;  // an OBJ file is as large as it is; its remeshes are estimated
  const core::SheetSpec spec = sheet_spec(c);
  const double faces = core::sheet_face_count(spec);
  if (faces > spec.max_faces)
    throw ConfigError(key_path + ".sheet", "nx x ny = " + std::to_string(spec.nx) + " x " + std::to_string(spec.ny) +
                                               " cells make " +
                                               core::face_budget_exceeded(faces, spec.max_faces, key_path + ".remesh.max_faces"));
}

ClothMeshPtr build_cloth(const ClothSpec& c, const std::string& key_path) {
  check_cloth_size(c, key_path);
  core::TriangleSoup soup;
  if (!c.mesh.empty() && c.obj_dialect == ObjDialect::Arcsim) {
    // ARCSim's material coordinates are metres whether they come from vt or from (x, y); the
    // cloth transform's scale (carried as uv_scale) scales all of them (ARCSIM_FORMAT.md §2.1).
    core::ObjReadOptions opt;
    opt.dialect = c.obj_dialect;
    soup = core::read_obj_soup(c.mesh, opt);
    for (auto& u : soup.u) u *= c.uv_scale;
  } else if (!c.mesh.empty()) {
    core::ObjReadOptions opt;
    opt.uv_scale = c.uv_scale;
    soup = core::read_obj_soup(c.mesh, opt);
  } else {
    soup = core::make_sheet(sheet_spec(c));
  }
  for (auto& x : soup.x) x = apply_transform(c.transform, x);
  ClothMeshPtr mesh(new core::ClothMesh(core::build_cloth_mesh(soup)));
  for (auto v : mesh->mesh().vertices()) {
    const core::Point3& p = mesh->x(v);
    const Eigen::Vector3d x(p.x(), p.y(), p.z());
    const Eigen::Vector3d vel = c.velocity + c.angular_velocity.cross(x - c.velocity_origin);
    mesh->velocity(v) = core::Vector3(vel.x(), vel.y(), vel.z());
  }
  if (mesh->num_faces() == 0) throw ConfigError(key_path, "the cloth has no faces");
  const int n = static_cast<int>(mesh->num_vertices());
  for (std::size_t k = 0; k < c.preserve_vertices.size(); ++k) {
    const int id = c.preserve_vertices[k];
    if (id < 0 || id >= n)
      throw ConfigError(key_path + ".preserve_vertices[" + std::to_string(k) + "]",
                        "vertex id " + std::to_string(id) + " is out of range (the cloth has " + std::to_string(n) + " vertices)");
    mesh->set_preserved(core::VertexId(static_cast<core::Mesh::size_type>(id)), true);
  }
  if (c.preserve_boundary)
    for (auto v : mesh->mesh().vertices())
      if (mesh->mesh().is_border(v)) mesh->set_preserved(v, true);
  return mesh;
}

std::vector<int> select_handle_vertices(const core::ClothMesh& cm, const HandleSpec& h,
                                        const std::string& key_path) {
  const int n = static_cast<int>(cm.num_vertices());
  std::vector<int> out;
  for (std::size_t k = 0; k < h.vertices.size(); ++k) {
    const int id = h.vertices[k];
    if (id < 0 || id >= n)
      throw ConfigError(key_path + ".vertices[" + std::to_string(k) + "]",
                        "vertex id " + std::to_string(id) + " is out of range (the cloth has " +
                            std::to_string(n) + " vertices)");
    out.push_back(id);
  }
  if (h.region_given) {
    for (auto v : cm.mesh().vertices()) {
      const core::Point2& u = cm.u(v);
      if (u.x() >= h.region.min.x() && u.x() <= h.region.max.x() && u.y() >= h.region.min.y() &&
          u.y() <= h.region.max.y())
        out.push_back(static_cast<int>(v.idx()));
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) throw ConfigError(key_path, "the handle selects no vertex (check 'region')");
  return out;
}

}  // namespace loom::experiments

namespace loom::experiments {

std::map<std::pair<double, double>, int> vertices_by_material_point(const core::ClothMesh& mesh) {
  std::map<std::pair<double, double>, int> out;
  for (auto v : mesh.mesh().vertices()) out[{mesh.u(v).x(), mesh.u(v).y()}] = static_cast<int>(v.idx());
  return out;
}

Eigen::Vector2d material_point_of(const core::ClothMesh& mesh, int vertex) {
  const core::Point2& u = mesh.u(core::VertexId(static_cast<core::Mesh::size_type>(vertex)));
  return {u.x(), u.y()};
}

}  // namespace loom::experiments
