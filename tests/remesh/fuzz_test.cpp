// Randomized operation sequences under the invariant checker (short runs; fuzz_slow.cpp runs
// longer ones), and the fuzzer's own checks: a refused operation that changes the mesh and a
// performed one that breaks its star are reported. Seeds are printed; LOOM_SEED overrides them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "loom/core/cloth_mesh.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/invariants.hpp"
#include "loom/remesh/fuzz.hpp"
#include "test_support.hpp"

using namespace loom;

namespace {

long performed(const remesh::FuzzResult& r) {
  return r.split.performed + r.flip.performed + r.collapse.performed + r.relocate.performed;
}

bool has_kind(const remesh::FuzzResult& r, const std::string& kind) {
  for (const auto& v : r.violations)
    if (v.kind == kind) return true;
  return false;
}

}  // namespace

TEST(Fuzz, ShippedMeshesHaveAtLeastTenThousandFaces) {
  for (const auto& name : remesh::fuzz_mesh_names()) {
    const core::TriangleSoup big = remesh::fuzz_mesh(name);
    EXPECT_GE(static_cast<long>(big.tris.size()), 10000) << name;
    EXPECT_LT(static_cast<long>(big.tris.size()), 13000) << name;  // the smallest refinement that does
    const core::TriangleSoup small = remesh::fuzz_mesh(name, 300);
    EXPECT_GE(static_cast<long>(small.tris.size()), 300) << name;
    EXPECT_LT(static_cast<long>(small.tris.size()), 1000) << name;
  }
  EXPECT_THROW(remesh::fuzz_mesh("sheet", 0), Error);
}

TEST(Fuzz, EveryMeshStaysValid) {
  const std::uint64_t seed = test::test_seed(20261213);
  for (const auto& name : remesh::fuzz_mesh_names()) {
    std::cout << "mesh " << name << " seed " << seed << "\n";
    SCOPED_TRACE("mesh " + name + " seed " + std::to_string(seed));
    core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh(name));
    remesh::FuzzOptions opt;
    opt.ops = 4000;
    opt.seed = seed;
    remesh::FuzzResult r = remesh::run_fuzz(m, opt);
    ASSERT_TRUE(r.ok) << name << " seed " << seed << " op " << r.op_index << " (" << r.op << ")\n"
                      << core::format_violations(r.violations);
    // Guard: the run really changed the mesh with every kind of operation.
    EXPECT_GT(r.splits, 100) << name;
    EXPECT_GT(r.flips, 100) << name;
    EXPECT_GT(r.collapses, 100) << name;
    EXPECT_GT(r.relocations, 50) << name;
    long tallied = 0;
    for (const auto& [why, n] : r.refused_by) tallied += n;
    EXPECT_EQ(tallied, r.refused);
    EXPECT_EQ(r.split.refused + r.flip.refused + r.collapse.refused + r.relocate.refused, r.refused);
    EXPECT_EQ(performed(r) + r.refused, opt.ops);
    EXPECT_EQ(r.attempted, opt.ops);
    EXPECT_EQ(r.local_checks, performed(r));
    EXPECT_EQ(r.unchanged_checks, r.refused);
    EXPECT_EQ(r.full_checks, 1 + opt.ops / opt.full_check_every);  // the initial mesh, every K, the end
    EXPECT_EQ(r.after.euler_characteristic, r.before.euler_characteristic);
    EXPECT_EQ(r.after.boundary_loops, r.before.boundary_loops);
    EXPECT_EQ(r.after.components, r.before.components);
    EXPECT_NEAR(r.after.material_area, r.before.material_area, 1e-12 * r.before.material_area);
  }
}

TEST(Fuzz, MostAttemptsArePerformedOnTheDefaultMesh) {
  const std::uint64_t seed = test::test_seed(3);
  std::cout << "seed " << seed << "\n";
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("hole"));
  remesh::FuzzOptions opt;
  opt.ops = 6000;
  opt.seed = seed;
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  ASSERT_TRUE(r.ok) << r.op << "\n" << core::format_violations(r.violations);
  EXPECT_GE(r.faces_initial, 10000);
  const double share = static_cast<double>(performed(r)) / static_cast<double>(r.attempted);
  std::cout << performed(r) << " of " << r.attempted << " performed; split " << r.split.performed << "/"
            << r.split.refused << ", flip " << r.flip.performed << "/" << r.flip.refused << ", collapse "
            << r.collapse.performed << "/" << r.collapse.refused << " (performed/refused)\n";
  for (const auto& [why, n] : r.refused_by) std::cout << "  " << why << " " << n << "\n";
  EXPECT_GE(share, 0.5) << performed(r) << " of " << r.attempted;
  // Each kind on its own is mostly legal too (the unguided share is the refusals' probe).
  for (const remesh::FuzzOpCounts* c : {&r.split, &r.flip, &r.collapse})
    EXPECT_GE(c->performed, c->refused);
  EXPECT_GT(r.wild, 0);
}

TEST(Fuzz, FaceCountOscillatesAroundTheTarget) {
  const std::uint64_t seed = test::test_seed(17);
  std::cout << "seed " << seed << "\n";
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("sheet", 2000));
  remesh::FuzzOptions opt;
  opt.ops = 8000;
  opt.seed = seed;
  opt.band = 0.2;
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  ASSERT_TRUE(r.ok) << r.op << "\n" << core::format_violations(r.violations);
  EXPECT_EQ(r.target_faces, std::lround(r.faces_initial / 0.8));
  EXPECT_GE(r.phases, 4);  // grown and shrunk at least twice
  // Within target × [0.8, 1.2], and close to both limits: never below the initial count.
  const double target = static_cast<double>(r.target_faces);
  EXPECT_LE(r.faces_max, 1.2 * target);
  EXPECT_GE(r.faces_max, 1.2 * target - 4);
  EXPECT_EQ(r.faces_min, r.faces_initial);
  EXPECT_GE(r.faces_min, 0.8 * target - 1);
  // An explicit target and band.
  core::ClothMesh m2 = core::build_cloth_mesh(remesh::fuzz_mesh("sheet", 2000));
  opt.target_faces = 1500;
  opt.band = 0.1;
  r = remesh::run_fuzz(m2, opt);
  ASSERT_TRUE(r.ok) << r.op << "\n" << core::format_violations(r.violations);
  EXPECT_GE(r.phases, 4);
  EXPECT_LE(r.faces_max, r.faces_initial);  // shrinks first, then stays within 1500 × [0.9, 1.1]
  EXPECT_GE(r.faces_min, 1350);
  EXPECT_LE(r.faces_min, 1354);
}

TEST(Fuzz, SameSeedSameSequence) {
  const std::uint64_t seed = test::test_seed(5);
  std::cout << "seed " << seed << "\n";
  remesh::FuzzOptions opt;
  opt.ops = 1500;
  opt.seed = seed;
  auto run = [&](std::uint64_t s, core::ClothMesh& m) {
    remesh::FuzzOptions o = opt;
    o.seed = s;
    return remesh::run_fuzz(m, o);
  };
  core::ClothMesh a = core::build_cloth_mesh(remesh::fuzz_mesh("hole", 1000));
  core::ClothMesh b = core::build_cloth_mesh(remesh::fuzz_mesh("hole", 1000));
  auto ra = run(seed, a), rb = run(seed, b);
  EXPECT_EQ(ra.splits, rb.splits);
  EXPECT_EQ(ra.flips, rb.flips);
  EXPECT_EQ(ra.collapses, rb.collapses);
  EXPECT_EQ(ra.refused_by, rb.refused_by);
  EXPECT_EQ(ra.faces_min, rb.faces_min);
  EXPECT_EQ(a.num_faces(), b.num_faces());
  // The same mesh, bit for bit.
  ASSERT_EQ(a.mesh().num_vertices(), b.mesh().num_vertices());
  for (core::VertexId v : a.mesh().vertices()) {
    ASSERT_FALSE(b.mesh().is_removed(v));
    EXPECT_EQ(a.u(v), b.u(v));
    EXPECT_EQ(a.x(v), b.x(v));
    EXPECT_EQ(a.mesh().halfedge(v), b.mesh().halfedge(v));
  }
  core::ClothMesh c = core::build_cloth_mesh(remesh::fuzz_mesh("hole", 1000));
  auto rc = run(seed + 1, c);
  EXPECT_TRUE(rc.splits != ra.splits || rc.collapses != ra.collapses || c.num_faces() != a.num_faces());
}

// The unchanged check must be able to fail: a hook changes the mesh after a refused operation,
// as a buggy refusal would, in ways the invariant checker cannot see.
TEST(Fuzz, ARefusedOperationThatChangesTheMeshIsReported) {
  const std::uint64_t seed = test::test_seed(11);
  std::cout << "seed " << seed << "\n";
  enum Corruption { NudgeX, NegativeZeroVelocity, RotateHalfedge, FaceSizing, AddVertex };
  for (Corruption how : {NudgeX, NegativeZeroVelocity, RotateHalfedge, FaceSizing, AddVertex}) {
    SCOPED_TRACE("corruption " + std::to_string(how));
    core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("hole", 1000));
    remesh::FuzzOptions opt;
    opt.ops = 3000;
    opt.seed = seed;
    long corrupted_at = -1;
    std::string where;
    opt.after_operation = [&](core::ClothMesh& cm, const remesh::FuzzEvent& ev) {
      if (ev.performed || corrupted_at >= 0) return;
      core::Mesh& mesh = cm.mesh();
      const core::EdgeId e(static_cast<core::Mesh::size_type>(ev.edge));
      core::VertexId v = mesh.vertex(e, 0);
      if (mesh.is_border(v, true)) v = mesh.vertex(e, 1);
      if (mesh.is_border(v, true)) return;  // wait for an edge with an interior end
      where = "vertex " + std::to_string(v.idx());
      switch (how) {
        case NudgeX: {
          const core::Point3 x = cm.x(v);
          cm.x(v) = core::Point3(std::nextafter(x.x(), 1e9), x.y(), x.z());  // one ulp
          break;
        }
        case NegativeZeroVelocity:  // equal to +0 as a double, not as bits
          ASSERT_EQ(cm.velocity(v).x(), 0.0);
          cm.velocity(v) = core::Vector3(-0.0, cm.velocity(v).y(), cm.velocity(v).z());
          break;
        case RotateHalfedge:  // another incoming halfedge: a valid mesh, but not the same one
          mesh.set_halfedge(v, mesh.opposite(mesh.next(mesh.halfedge(v))));
          ASSERT_TRUE(core::check_invariants(cm).ok());
          break;
        case FaceSizing: {
          const core::FaceId f = mesh.face(mesh.halfedge(v));
          cm.face_sizing(f)(0, 0) += 1.0;
          where = "face " + std::to_string(f.idx());
          break;
        }
        case AddVertex:
          mesh.add_vertex(core::Point3(0, 0, 0));
          where = "mesh";
          break;
      }
      corrupted_at = ev.op_index;
    };
    remesh::FuzzResult r = remesh::run_fuzz(m, opt);
    ASSERT_GE(corrupted_at, 0) << "no refused operation on an edge with an interior end";
    ASSERT_FALSE(r.ok);
    EXPECT_EQ(r.op_index, corrupted_at);  // caught at once, not at the next whole-mesh check
    EXPECT_EQ(r.op.rfind("refused ", 0), 0u) << r.op;
    ASSERT_TRUE(has_kind(r, "refused_operation_changed_mesh")) << core::format_violations(r.violations);
    EXPECT_EQ(r.violations.front().where, where) << core::format_violations(r.violations);
  }
}

// The touched-star check must be able to fail too: a hook inverts a triangle of the star of a
// performed operation, with the whole-mesh check left to the end of the run.
TEST(Fuzz, APerformedOperationThatBreaksItsStarIsReportedAtOnce) {
  const std::uint64_t seed = test::test_seed(12);
  std::cout << "seed " << seed << "\n";
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("sheet", 1000));
  remesh::FuzzOptions opt;
  opt.ops = 2000;
  opt.seed = seed;
  opt.full_check_every = 0;
  long corrupted_at = -1;
  opt.after_operation = [&](core::ClothMesh& cm, const remesh::FuzzEvent& ev) {
    if (!ev.performed || corrupted_at >= 0 || ev.op_index < 100 || std::string(ev.kind) != "split") return;
    const core::VertexId v(static_cast<core::Mesh::size_type>(ev.touched.at(0)));
    cm.u(v) = core::Point2(cm.u(v).x() + 10, cm.u(v).y());  // far outside its star: triangles invert
    corrupted_at = ev.op_index;
  };
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  ASSERT_GE(corrupted_at, 0);
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.op_index, corrupted_at);
  EXPECT_TRUE(has_kind(r, "inverted_material_triangle")) << core::format_violations(r.violations);
  EXPECT_FALSE(r.after.ok());  // the whole-mesh report of the broken mesh comes with it
}

TEST(Fuzz, TheHookSeesEveryOperationAndCorruptsNothingByItself) {
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("holes", 1000));
  remesh::FuzzOptions opt;
  opt.ops = 1000;
  opt.seed = test::test_seed(13);
  std::cout << "seed " << opt.seed << "\n";
  long seen = 0, refusals = 0;
  opt.after_operation = [&](core::ClothMesh&, const remesh::FuzzEvent& ev) {
    EXPECT_EQ(ev.op_index, seen);
    ++seen;
    refusals += !ev.performed;
    EXPECT_EQ(ev.touched.empty(), !ev.performed);
  };
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  EXPECT_TRUE(r.ok) << core::format_violations(r.violations);
  EXPECT_EQ(seen, opt.ops);
  EXPECT_EQ(refusals, r.refused);
}

TEST(Fuzz, ReportsABrokenInitialMesh) {
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("sheet", 100));
  // Invert one material triangle behind the mesh's back: the fuzzer must report it.
  auto v = *m.mesh().vertices().begin();
  m.u(v) = core::Point2(5, 5);
  remesh::FuzzOptions opt;
  opt.ops = 10;
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.op, "initial mesh");
  EXPECT_FALSE(r.violations.empty());
}

TEST(Fuzz, BadOptionsAreClearErrors) {
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("sheet", 100));
  auto message = [&](const remesh::FuzzOptions& opt) -> std::string {
    try {
      remesh::run_fuzz(m, opt);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  remesh::FuzzOptions opt;
  opt.ops = -1;
  EXPECT_NE(message(opt).find("ops must be non-negative (got -1)"), std::string::npos) << message(opt);
  opt = {};
  opt.band = 1.5;
  EXPECT_NE(message(opt).find("band must lie in [0, 1) (got 1.5)"), std::string::npos) << message(opt);
  opt = {};
  opt.candidates = 0;
  EXPECT_NE(message(opt).find("candidates"), std::string::npos) << message(opt);
  opt = {};
  opt.wild_share = -0.1;
  EXPECT_NE(message(opt).find("wild_share must lie in [0, 1] (got -0.1)"), std::string::npos) << message(opt);
  opt = {};
  opt.full_check_every = -2;
  EXPECT_NE(message(opt).find("full_check_every"), std::string::npos) << message(opt);
}

TEST(Fuzz, UnknownMeshNameIsAClearError) {
  try {
    remesh::fuzz_mesh("torus");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown mesh 'torus'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two-components"), std::string::npos) << e.what();
  }
}

// Found by this fuzzer: on the small "hole" mesh the hole's corner at u = (6/11, 6/11) is a
// corner of the reference only by one ulp (its neighbours (5/11, 7/11), (7/11, 5/11) are on the
// line x + y = 12/11 up to rounding); after the boundary edges at it were split, the rounded
// midpoints were exactly collinear with it, so can_collapse allowed removing it and
// check_invariants reported boundary_corner_missing at operation 486 (a collapse). make_reference
// now marks every reference corner preserved, and the operations never collapse a preserved vertex.
TEST(Fuzz, ACollapseNeverRemovesAReferenceCornerOfADiagonalBoundary) {
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("hole", 200));
  remesh::FuzzOptions opt;
  opt.ops = 500;
  opt.seed = 14;
  opt.full_check_every = 1;
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  EXPECT_TRUE(r.ok) << "op " << r.op_index << " (" << r.op << ")\n" << core::format_violations(r.violations);
}

// The same on the "holes" mesh: its corner at u = (6/7, 6/7) was removed by seeds 32, 33, 34, 36
// and 37 (operations 1132 to 2094); every seed's whole mesh is checked every 100 operations.
TEST(Fuzz, ACollapseNeverRemovesAReferenceCornerOfTwoHoles) {
  for (std::uint64_t seed = 30; seed <= 37; ++seed) {
    core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("holes", 300));
    remesh::FuzzOptions opt;
    opt.ops = 2500;
    opt.seed = seed;
    opt.full_check_every = 100;
    remesh::FuzzResult r = remesh::run_fuzz(m, opt);
    EXPECT_TRUE(r.ok) << "seed " << seed << ", op " << r.op_index << " (" << r.op << ")\n"
                      << core::format_violations(r.violations);
    EXPECT_GT(r.collapse.performed, 500) << "seed " << seed;
  }
}

// On the seamed tube: seam splits happen, and a seam broken after an operation (one side of a
// node moved in the world) is reported at once by the local check.
TEST(Fuzz, ASeamOpenedByAnOperationIsReportedAtOnce) {
  const std::uint64_t seed = test::test_seed(15);
  std::cout << "seed " << seed << "\n";
  core::ClothMesh m = core::build_cloth_mesh(remesh::fuzz_mesh("seamed", 1000));
  remesh::FuzzOptions opt;
  opt.ops = 3000;
  opt.seed = seed;
  opt.full_check_every = 0;
  long corrupted_at = -1, seam_splits_seen = 0;
  opt.after_operation = [&](core::ClothMesh& cm, const remesh::FuzzEvent& ev) {
    if (!ev.performed || std::string(ev.kind) != "split" || ev.touched.size() != 2) return;
    ++seam_splits_seen;  // a sewn edge: the new vertex and its partner
    if (corrupted_at >= 0 || seam_splits_seen < 5) return;
    const core::VertexId v(static_cast<core::Mesh::size_type>(ev.touched.at(1)));
    cm.x(v) = core::Point3(cm.x(v).x(), cm.x(v).y(), cm.x(v).z() + 1e-9);
    corrupted_at = ev.op_index;
  };
  remesh::FuzzResult r = remesh::run_fuzz(m, opt);
  ASSERT_GE(corrupted_at, 0) << "fewer than 5 seam splits in " << opt.ops << " operations";
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.op_index, corrupted_at);
  EXPECT_TRUE(has_kind(r, "seam_open")) << core::format_violations(r.violations);
  EXPECT_GE(r.seam_splits, 5);
}
