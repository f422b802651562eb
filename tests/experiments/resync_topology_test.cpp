// Simulation::resync_from_mesh keys the sparsity pattern (State::topology_version) on the
// triangles and hinges: re-exporting an unchanged mesh, or one whose vertices only moved, keeps
// the key (what is keyed on it: SystemMatrix::matches, the collision stage's meshes); a remesh
// that changes the triangles bumps it. State::rebuild_version (the key of the nested-dissection
// order and the multigrid hierarchy, which depend on u and x) changes on every resync.
#include <gtest/gtest.h>

#include "loom/core/params_io.hpp"
#include "loom/experiments/scene.hpp"
#include "loom/experiments/sim/simulation.hpp"
#include "loom/remesh/remesher.hpp"
#include "loom/remesh/size_spec.hpp"

using loom::core::json;
namespace ex = loom::experiments;

TEST(ResyncTopology, KeyChangesOnlyWithTheTriangles) {
  const json cloth = {{"sheet", {{"width", 0.2}, {"height", 0.2}, {"nx", 4}, {"ny", 4}}},
                      {"remesh", {{"sizing", {{"size_min", 0.02}, {"size_max", 0.05}}}}}};
  ex::Simulation sim(ex::scene_from_json({{"cloths", {cloth}}, {"end_frame", 1}}, "", "."));
  const long start = sim.state(0).topology_version;
  const loom::physics::State before = sim.state(0);

  const long rebuilt = sim.state(0).rebuild_version;
  sim.resync_from_mesh(0);
  EXPECT_EQ(sim.state(0).topology_version, start) << "the mesh did not change";
  EXPECT_EQ(sim.state(0).rebuild_version, rebuilt + 1);
  EXPECT_EQ(sim.state(0).faces, before.faces);
  EXPECT_EQ(sim.state(0).x, before.x);

  sim.advance_frame();  // the vertices move; the triangles stay
  sim.sync_meshes();
  sim.resync_from_mesh(0);
  EXPECT_EQ(sim.state(0).topology_version, start);
  EXPECT_NE(sim.state(0).x, before.x) << "the sheet should have fallen";

  const loom::remesh::RemeshParams& p = sim.scene().cloths[0].remesh;
  const auto stats = loom::remesh::remesh_static(sim.mesh(0), p, loom::remesh::uniform_metric(0.02));
  ASSERT_GT(stats.splits, 0) << "the finer size must split edges";
  sim.resync_from_mesh(0);
  EXPECT_EQ(sim.state(0).topology_version, start + 1);
  EXPECT_GT(sim.state(0).num_faces(), before.num_faces());
  const long refined = sim.state(0).topology_version;
  sim.resync_from_mesh(0);
  EXPECT_EQ(sim.state(0).topology_version, refined);
}
