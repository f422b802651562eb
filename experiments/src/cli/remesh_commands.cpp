// loom remesh, loom quality, loom fuzz: static remeshing to an analytic field, mesh quality,
// and random operation sequences under the invariant checker.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <ostream>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"
#include "loom/core/invariants.hpp"
#include "loom/core/obj_io.hpp"
#include "loom/experiments/cli.hpp"
#include "loom/remesh/fuzz.hpp"
#include "loom/remesh/quality.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"
#include "loom/remesh/sizing_field.hpp"

namespace loom::experiments {

namespace {
std::string remesh_fuzz_usage() {
  return "loom fuzz [--mesh sheet|hole|holes|two-components|seamed|M.obj] [--faces N] [--ops N] [--seed S] "
         "[--check-every K] [--json]";
}
}  // namespace

namespace {
// --max-faces N: the triangle budget (remesh.max_faces), checked against the estimate before
// remeshing starts.
int max_faces_option(const Args& args, int fallback) {
  const long n = args.get_int("max-faces", fallback);
  if (n < 1 || n > std::numeric_limits<int>::max())
    throw Error("--max-faces: expected a triangle count from 1 to " + std::to_string(std::numeric_limits<int>::max()) +
                ", got " + std::to_string(n));
  return static_cast<int>(n);
}
// --smooth-sweeps N / --swap-sweeps N (remesh.improve): 0 to 1000.
int sweeps_option(const Args& args, const std::string& name, int fallback) {
  const long n = args.get_int(name, fallback);
  if (n < 0 || n > 1000) throw Error("--" + name + ": expected a sweep count from 0 to 1000, got " + std::to_string(n));
  return static_cast<int>(n);
}
}  // namespace

int cmd_remesh(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  Args args(argv, {{"size", true}, {"o", true}, {"json", false}, {"no-improve", false}, {"smooth-sweeps", true},
                   {"swap-sweeps", true}, {"max-faces", true}});
  const std::string usage =
      "usage: loom remesh MESH.obj --size SPEC -o OUT.obj [--no-improve] [--smooth-sweeps N] [--swap-sweeps N] "
      "[--max-faces N] [--json]";
  if (args.positional().size() != 1 || !args.has("size") || !args.has("o")) throw Error(usage);
  remesh::MetricField metric = remesh::parse_size_spec(args.get("size"));
  remesh::RemeshParams params;
  params.max_faces = max_faces_option(args, params.max_faces);
  // The quality passes (remesh.improve): on by default; --no-improve is the plain remesher.
  params.improve.smooth_sweeps = sweeps_option(args, "smooth-sweeps", args.has("no-improve") ? 0 : params.improve.smooth_sweeps);
  params.improve.swap_sweeps = sweeps_option(args, "swap-sweeps", args.has("no-improve") ? 0 : params.improve.swap_sweeps);
  if (args.has("no-improve")) params.improve.collapse_sweeps = 0;
  core::ClothMesh mesh = core::read_obj(args.positional()[0]);
  const core::InvariantReference ref = core::make_reference(mesh);
  // Refused before anything is split when the estimate exceeds --max-faces (RemeshError).
  remesh::RemeshStats st = remesh::remesh_static(mesh, params, metric);
  core::InvariantReport rep = core::check_invariants(mesh, &ref);
  if (!rep.ok()) {
    err << "loom remesh: invariants broken after remeshing:\n" << core::format_violations(rep.violations) << "\n";
    return 1;
  }
  core::write_obj(mesh, args.get("o"));
  core::json j = {{"splits", st.splits}, {"split_redirects", st.split_redirects}, {"flips", st.flips}, {"collapses", st.collapses},
                  {"relocations", st.relocations}, {"quality_swaps", st.quality_swaps}, {"corner_splits", st.corner_splits}, {"worst_collapses", st.worst_collapses}, {"world_refused_flips", st.world_refused_flips}, {"world_refused_collapses", st.world_refused_collapses}, {"improve_seconds", st.improve_seconds},
                  {"estimated_faces", st.estimated_faces}, {"split_converged", st.split_converged}, {"collapse_converged", st.collapse_converged},
                  {"flip_caps", st.flip_caps}, {"collapses_left", st.collapses_left},
                  {"vertices", mesh.num_vertices()}, {"faces", mesh.num_faces()}, {"output", args.get("o")}};
  // A loop bound that stopped a loop leaves a valid mesh that is not fully optimised: say so.
  if (st.flip_caps > 0)
    err << "loom remesh: warning: " << st.flip_caps << " flip loop(s) stopped at their bound (flip_round_factor "
        << num(params.flip_round_factor) << " x vertices rounds) with edges still wanting to flip\n";
  if (st.collapses_left > 0)
    err << "loom remesh: warning: the collapse loop stopped at collapse_rounds_max (" << params.collapse_rounds_max
        << ") with " << st.collapses_left << " collapses still legal\n";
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
  Args args(argv, {{"mesh", true}, {"ops", true}, {"seed", true}, {"faces", true}, {"check-every", true}, {"json", false}});
  if (!args.positional().empty())
    throw Error("unexpected argument '" + args.positional()[0] + "' (usage: " + remesh_fuzz_usage() + ")");
  remesh::FuzzOptions opt;
  opt.ops = args.get_int("ops", opt.ops);
  const long seed = args.get_int("seed", static_cast<long>(opt.seed));
  const long faces = args.get_int("faces", remesh::kFuzzDefaultFaces);
  opt.full_check_every = args.get_int("check-every", opt.full_check_every);
  if (opt.ops < 0) throw Error("--ops must be non-negative (got " + std::to_string(opt.ops) + ")");
  if (seed < 0) throw Error("--seed must be non-negative (got " + std::to_string(seed) + ")");
  if (faces < 1) throw Error("--faces must be positive (got " + std::to_string(faces) + ")");
  if (opt.full_check_every < 0)
    throw Error("--check-every must be non-negative (got " + std::to_string(opt.full_check_every) + ")");
  opt.seed = static_cast<std::uint64_t>(seed);
  const std::string name = args.get("mesh", "hole");
  const auto known = remesh::fuzz_mesh_names();
  const bool named = std::find(known.begin(), known.end(), name) != known.end();
  const bool is_file = !named && (std::filesystem::exists(name) ||
                                  (name.size() > 4 && name.substr(name.size() - 4) == ".obj"));
  if (is_file && args.has("faces")) throw Error("--faces applies to the named meshes only, not to the file " + name);
  core::ClothMesh mesh = is_file ? core::read_obj(name) : core::build_cloth_mesh(remesh::fuzz_mesh(name, faces));
  remesh::FuzzResult r = remesh::run_fuzz(mesh, opt);

  const long performed = r.split.performed + r.flip.performed + r.collapse.performed + r.relocate.performed;
  core::json j = {{"mesh", name}, {"seed", opt.seed}, {"ops", opt.ops}, {"ok", r.ok},
                  {"attempted", r.attempted}, {"performed", performed},
                  {"splits", r.splits}, {"flips", r.flips}, {"collapses", r.collapses}, {"relocations", r.relocations}, {"refused", r.refused},
                  {"wild", r.wild}, {"seam_splits", r.seam_splits}, {"seam_collapses", r.seam_collapses}};
  j["by_kind"] = core::json::object();
  const std::pair<const char*, const remesh::FuzzOpCounts*> kinds[] = {
      {"split", &r.split}, {"flip", &r.flip}, {"collapse", &r.collapse}, {"relocate", &r.relocate}};
  for (const auto& [kind, c] : kinds) {
    core::json by = core::json::object();
    const std::string prefix = std::string(kind) + ":";
    for (const auto& [why, n] : r.refused_by)
      if (why.rfind(prefix, 0) == 0) by[why.substr(prefix.size())] = n;
    j["by_kind"][kind] = {{"performed", c->performed}, {"refused", c->refused}, {"refused_by", by}};
  }
  j["refused_by"] = core::json::object();
  for (const auto& [why, n] : r.refused_by) j["refused_by"][why] = n;
  j["faces"] = mesh.num_faces();
  j["face_counts"] = {{"initial", r.faces_initial}, {"target", r.target_faces}, {"min", r.faces_min},
                      {"max", r.faces_max}, {"final", r.faces_final}, {"phases", r.phases}};
  j["checks"] = {{"local", r.local_checks}, {"unchanged", r.unchanged_checks}, {"full", r.full_checks},
                 {"full_check_every", opt.full_check_every}};
  j["euler_characteristic"] = {r.before.euler_characteristic, r.after.euler_characteristic};
  j["boundary_loops"] = {r.before.boundary_loops, r.after.boundary_loops};
  j["material_area"] = {r.before.material_area, r.after.material_area};
  if (!r.ok) {
    j["violation"] = {{"op_index", r.op_index}, {"op", r.op}};
    err << "loom fuzz: violation with seed " << opt.seed << " at operation " << r.op_index << " (" << r.op
        << ") on mesh " << name << ":\n"
        << core::format_violations(r.violations) << "\n";
  }
  if (args.has("json")) {
    out << j.dump(2) << "\n";
    return r.ok ? 0 : 1;
  }
  const double share = r.attempted ? static_cast<double>(performed) / static_cast<double>(r.attempted) : 0.0;
  out << (r.ok ? "ok" : "VIOLATION") << ": mesh " << name << ", seed " << opt.seed << ", " << r.attempted
      << " operations attempted, " << performed << " performed (" << num(std::round(1000 * share) / 10) << "%), "
      << r.refused << " refused (" << r.wild << " attempts unguided)\n";
  for (const auto& [kind, c] : kinds) {
    out << "  " << kind << ": " << c->performed << " performed, " << c->refused << " refused";
    std::string why;
    for (const auto& [w, n] : j["by_kind"][kind]["refused_by"].items()) why += (why.empty() ? "" : ", ") + w + " " + n.dump();
    out << (why.empty() ? "" : " (" + why + ")") << "\n";
  }
  out << "  faces: " << r.faces_initial << " initially, target " << r.target_faces << ", between " << r.faces_min
      << " and " << r.faces_max << ", " << r.faces_final << " at the end (" << r.phases << " phases)\n";
  out << "  checks: " << r.local_checks << " touched-star checks, " << r.unchanged_checks
      << " refused operations compared unchanged, " << r.full_checks << " whole-mesh invariant checks (every "
      << opt.full_check_every << " operations and at the end)\n";
  return r.ok ? 0 : 1;
}

}  // namespace loom::experiments
