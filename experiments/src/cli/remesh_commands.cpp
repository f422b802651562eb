// loom remesh, loom quality, loom fuzz: static remeshing to an analytic field, mesh quality,
// and random operation sequences under the invariant checker.
#include <ostream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/remesh/fuzz.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"
#include "loom/remesh/sizing_field.hpp"

namespace loom::experiments {

int cmd_remesh(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"size", true}, {"o", true}, {"json", false}, {"relax", false}});
  const std::string usage = "usage: loom remesh MESH.obj --size SPEC -o OUT.obj [--relax] [--json]";
  if (args.positional().size() != 1 || !args.has("size") || !args.has("o")) throw Error(usage);
  remesh::MetricField metric = remesh::parse_size_spec(args.get("size"));
  core::ClothMesh mesh = core::read_obj(args.positional()[0]);
  const core::InvariantReference ref = core::make_reference(mesh);
  remesh::RemeshParams params;
  params.relax_vertices = args.has("relax");  // research option: tangential vertex relaxation
  remesh::RemeshStats st = remesh::remesh_static(mesh, params, metric);
  core::InvariantReport rep = core::check_invariants(mesh, &ref);
  if (!rep.ok()) {
    err << "loom remesh: invariants broken after remeshing:\n" << core::format_violations(rep.violations) << "\n";
    return 1;
  }
  core::write_obj(mesh, args.get("o"));
  core::json j = {{"splits", st.splits}, {"flips", st.flips}, {"collapses", st.collapses},
                  {"relocations", st.relocations}, {"split_converged", st.split_converged}, {"collapse_converged", st.collapse_converged},
                  {"vertices", mesh.num_vertices()}, {"faces", mesh.num_faces()}, {"output", args.get("o")}};
  if (args.has("json"))
    out << j.dump(2) << "\n";
  else
    out << "remeshed: " << j.dump() << "\n";
  return 0;
}

int cmd_quality(const std::vector<std::string>& argv, std::ostream& out, std::ostream&) {
  Args args(argv, {{"size", true}, {"json", false}});
  if (args.positional().size() != 1) throw Error("usage: loom quality MESH.obj [--size SPEC] [--json]");
  core::ClothMesh mesh = core::read_obj(args.positional()[0]);
  if (args.has("size"))
    remesh::apply_metric(mesh, remesh::parse_size_spec(args.get("size")));
  else
    remesh::compute_sizing(mesh, remesh::SizingParams{});  // the dynamic sizing field of the mesh as it is
  remesh::QualityReport q = remesh::measure_quality(mesh);
  core::json j = remesh::quality_to_json(q);
  if (args.has("json")) {
    out << j.dump(2) << "\n";
  } else {
    out << q.triangles << " triangles, " << q.edges << " edges\n";
    for (const char* space : {"material", "world", "metric"})
      out << space << ": min angle " << j[space]["min_angle_deg"].dump() << ", aspect " << j[space]["aspect"].dump() << "\n";
    out << "metric edge size: " << j["metric"]["edge_size"].dump() << "\n";
  }
  return 0;
}

int cmd_fuzz(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"mesh", true}, {"ops", true}, {"seed", true}});
  remesh::FuzzOptions opt;
  opt.ops = args.get_int("ops", opt.ops);
  long seed = args.get_int("seed", static_cast<long>(opt.seed));
  if (opt.ops < 0) throw Error("--ops must be non-negative (got " + std::to_string(opt.ops) + ")");
  if (seed < 0) throw Error("--seed must be non-negative (got " + std::to_string(seed) + ")");
  opt.seed = static_cast<std::uint64_t>(seed);
  const std::string name = args.get("mesh", "hole");
  const bool is_file = name.size() > 4 && name.substr(name.size() - 4) == ".obj";
  core::ClothMesh mesh = is_file ? core::read_obj(name) : core::build_cloth_mesh(remesh::fuzz_mesh(name));
  remesh::FuzzResult r = remesh::run_fuzz(mesh, opt);
  core::json j = {{"mesh", name}, {"seed", opt.seed}, {"ops", opt.ops}, {"ok", r.ok},
                  {"splits", r.splits}, {"flips", r.flips}, {"collapses", r.collapses}, {"refused", r.refused},
                  {"euler_characteristic", {r.before.euler_characteristic, r.after.euler_characteristic}},
                  {"boundary_loops", {r.before.boundary_loops, r.after.boundary_loops}},
                  {"material_area", {r.before.material_area, r.after.material_area}},
                  {"faces", mesh.num_faces()}};
  j["refused_by"] = core::json::object();
  for (const auto& [why, n] : r.refused_by) j["refused_by"][why] = n;
  if (!r.ok) {
    err << "loom fuzz: violation with seed " << opt.seed << " at operation " << r.op_index << " (" << r.op
        << ") on mesh " << name << ":\n"
        << core::format_violations(r.violations) << "\n";
    out << j.dump() << "\n";
    return 1;
  }
  out << "ok: " << j.dump() << "\n";
  return 0;
}

}  // namespace loom::experiments
