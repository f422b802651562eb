// Scene cloths -> ClothMesh (one of the few CGAL translation units of experiments).
#include "loom/experiments/sim/scene_mesh.hpp"

#include <algorithm>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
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

ClothMeshPtr build_cloth(const ClothSpec& c, const std::string& key_path) {
  core::TriangleSoup soup;
  if (!c.mesh.empty()) {
    core::ObjReadOptions opt;
    opt.uv_scale = c.uv_scale;
    soup = core::read_obj_soup(c.mesh, opt);
  } else {
    core::SheetSpec spec;
    spec.width = c.sheet.width;
    spec.height = c.sheet.height;
    spec.nx = c.sheet.nx;
    spec.ny = c.sheet.ny;
    spec.pattern = c.sheet.pattern;
    for (const auto& h : c.sheet.holes) spec.holes.emplace_back(h.min, h.max);
    soup = core::make_sheet(spec);
  }
  for (auto& x : soup.x) x = apply_transform(c.transform, x);
  ClothMeshPtr mesh(new core::ClothMesh(core::build_cloth_mesh(soup)));
  for (auto v : mesh->mesh().vertices())
    mesh->velocity(v) = core::Vector3(c.velocity.x(), c.velocity.y(), c.velocity.z());
  if (mesh->num_faces() == 0) throw ConfigError(key_path, "the cloth has no faces");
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
