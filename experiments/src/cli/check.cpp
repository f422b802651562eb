// loom check MESH.obj [--json]: the invariant checker on a mesh file.
#include <cmath>
#include <ostream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/core/params_io.hpp"
#include "loom/experiments/cli.hpp"

#include <algorithm>

namespace loom::experiments {

int cmd_check(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"json", false}, {"uv-scale", true}});
  if (args.positional().size() != 1) throw Error("usage: loom check MESH.obj [--json] [--uv-scale S]");
  const std::string path = args.positional()[0];
  const bool as_json = args.has("json");
  core::ObjReadOptions opt;
  opt.uv_scale = args.get_double("uv-scale", 1.0);
  if (!(opt.uv_scale > 0) || !std::isfinite(opt.uv_scale))
    throw Error("--uv-scale: expected a positive, finite scale (material metres per vt unit), got '" +
                args.get("uv-scale") + "'");

  auto report = [&](bool ok, const std::vector<core::Violation>& vs, const core::json& stats) {
    if (as_json) {
      core::json j;
      j["ok"] = ok;
      j["file"] = path;
      j["violations"] = core::json::array();
      for (const auto& v : vs) j["violations"].push_back({{"kind", v.kind}, {"where", v.where}, {"detail", v.detail}});
      if (!stats.is_null()) j["stats"] = stats;
      out << j.dump(2) << "\n";
    } else if (ok) {
      out << "ok: " << path << ": " << stats.dump() << "\n";
    } else {
      out << path << ": " << vs.size() << " violation" << (vs.size() == 1 ? "" : "s") << "\n"
          << core::format_violations(vs, 200) << "\n";
    }
  };

  core::TriangleSoup soup;
  try {
    soup = core::read_obj_soup(path, opt);
  } catch (const ParseError& e) {
    if (as_json) {
      report(false, {{"unreadable", e.file() + (e.line() > 0 ? ":" + std::to_string(e.line()) : ""), e.what()}}, {});
    }
    err << "loom check: " << e.what() << "\n";
    return 2;
  } catch (const MeshError& e) {  // no vt and not flat: no material coordinates
    report(false, {{"no_material_coordinates", path, e.what()}}, {});
    return 1;
  }
  auto vs = core::validate_soup(soup);
  if (!vs.empty()) {
    report(false, vs, {});
    return 1;
  }
  core::ClothMesh mesh = core::build_cloth_mesh(soup);
  core::InvariantReport r = core::check_invariants(mesh);
  core::json stats = {{"vertices", mesh.num_vertices()}, {"edges", mesh.num_edges()},
                      {"faces", mesh.num_faces()}, {"euler_characteristic", r.euler_characteristic},
                      {"boundary_loops", r.boundary_loops}, {"components", r.components},
                      {"material_area", r.material_area}};
  if (mesh.has_seams()) {  // sewn edges (pairs of sewn boundary edges) and world points
    long sewn = 0;
    for (auto h : mesh.mesh().halfedges()) sewn += mesh.seam(h);
    stats["sewn_edges"] = sewn / 2;
    stats["world_nodes"] = soup.node.empty() ? 0 : *std::max_element(soup.node.begin(), soup.node.end()) + 1;
  }
  report(r.ok(), r.violations, stats);
  return r.ok() ? 0 : 1;
}

}  // namespace loom::experiments
