// Fuzzing the operations layer against the invariant checker.
#include "loom/remesh/fuzz.hpp"

#include <random>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/sheet.hpp"
#include "loom/remesh/operations.hpp"

namespace loom::remesh {

using core::Mesh;

std::vector<std::string> fuzz_mesh_names() { return {"sheet", "hole", "holes", "two-components"}; }

core::TriangleSoup fuzz_mesh(const std::string& name) {
  core::SheetSpec s;
  s.nx = s.ny = 8;
  if (name == "sheet") return core::make_sheet(s);
  if (name == "hole") {
    s.holes.push_back({Eigen::Vector2d(0.3, 0.3), Eigen::Vector2d(0.6, 0.6)});
    return core::make_sheet(s);
  }
  if (name == "holes") {
    s.holes.push_back({Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(0.4, 0.4)});
    s.holes.push_back({Eigen::Vector2d(0.6, 0.5), Eigen::Vector2d(0.9, 0.9)});
    return core::make_sheet(s);
  }
  if (name == "two-components") {
    s.nx = s.ny = 6;
    core::TriangleSoup a = core::make_sheet(s), b = core::make_sheet(s);
    const int offset = static_cast<int>(a.x.size());
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      a.x.push_back(b.x[i] + Eigen::Vector3d(2, 0, 0));
      a.u.push_back(b.u[i] + Eigen::Vector2d(2, 0));
    }
    for (auto t : b.tris) a.tris.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    a.source = "two 6x6 sheets";
    return a;
  }
  std::string known;
  for (const auto& n : fuzz_mesh_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("fuzz: unknown mesh '" + name + "' (known: " + known + ", or an OBJ file)");
}

FuzzResult run_fuzz(core::ClothMesh& cm, const FuzzOptions& opt) {
  Mesh& m = cm.mesh();
  FuzzResult r;
  const core::InvariantReference ref = core::make_reference(cm);
  r.before = core::check_invariants(cm, &ref);
  r.after = r.before;
  if (!r.before.ok()) {
    r.ok = false;
    r.op = "initial mesh";
    r.violations = r.before.violations;
    return r;
  }
  RemeshParams params;
  params.sizing.aspect_min = opt.aspect_min;
  MeshOperations ops(cm, params);
  std::mt19937_64 rng(opt.seed);
  const double initial_faces = static_cast<double>(cm.num_faces());
  auto random_edge = [&]() {
    std::uniform_int_distribution<std::size_t> pick(0, m.num_edges() - 1);
    core::EdgeId e;
    do e = core::EdgeId(static_cast<Mesh::size_type>(pick(rng)));
    while (m.is_removed(e));
    return e;
  };
  for (long i = 0; i < opt.ops; ++i) {
    // Kind of operation: uniform, biased to keep the face count within its limits.
    double faces = static_cast<double>(cm.num_faces());
    std::uniform_int_distribution<int> kind_dist(0, 2);
    int kind = kind_dist(rng);
    if (faces > opt.growth_limit * initial_faces && kind == 0) kind = 2;
    if (faces < opt.shrink_limit * initial_faces && kind == 2) kind = 0;
    core::EdgeId e = random_edge();
    std::string what;
    OpStatus status;
    if (kind == 0) {
      what = "split";
      status = ops.split(e).status;
    } else if (kind == 1) {
      what = "flip";
      status = ops.flip(e);
    } else {
      what = "collapse";
      std::uniform_int_distribution<int> side(0, 1);
      status = ops.collapse(m.halfedge(e, side(rng))).status;
    }
    const bool done = status == OpStatus::Done;
    (kind == 0 ? r.splits : kind == 1 ? r.flips : r.collapses) += done;
    if (!done) {
      ++r.refused;
      ++r.refused_by[what + ":" + to_string(status)];
    }
    // Checked after every operation, refused ones included (a refusal must not change the mesh).
    r.after = core::check_invariants(cm, &ref);
    if (!r.after.ok()) {
      r.ok = false;
      r.op_index = i;
      r.op = std::string(done ? "" : "refused ") + what + " of edge " + std::to_string(e.idx());
      r.violations = r.after.violations;
      return r;
    }
  }
  return r;
}

}  // namespace loom::remesh
