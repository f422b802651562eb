// ARCSim's default repulsion thickness (1 mm) on experiments/arcsim/conf/square.json: the square
// is lifted by two corners, released, and falls onto itself on the ground, with strain limiting
// off. The fold is where the contact iterations once accepted a correction of 1.27 m (the
// penalty range is 2 mm) and the cloth blew up (max stretch 77.6, then impact zones that could
// not be solved); with the trust region (integrator.contact_trust_region) the knit stays below
// 2 in stretch. At the last frame the separation after one remesh cannot resolve every
// cloth-cloth pair; that remesh is undone (collision.separation_rollback) and the run completes
// with 0 penetrations at every frame.
#include <gtest/gtest.h>

#include <string>

#include "loom/core/params_io.hpp"
#include "test_support.hpp"

using loom::core::json;

TEST(ArcsimSquareSlow, FoldOntoItselfCompletesWithRolledBackRemeshes) {
  const std::string dir = loom::test::temp_dir();
  const auto r = loom::test::run_loom("run " + loom::test::source_dir() + "/experiments/arcsim/conf/square.json --out " +
                                      dir + "/out --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json s = json::parse(loom::test::read_file(dir + "/out/summary.json"));
  EXPECT_EQ(s["status"], "completed");
  EXPECT_EQ(s["frames"], 75);
  EXPECT_EQ(s["penetrations_max"], 0.0);
  EXPECT_TRUE(s["invariants_ok"].get<bool>());
  EXPECT_GE(s["remesh_rollbacks_total"].get<double>(), 1.0);
  EXPECT_LT(s["max_stretch_max"].get<double>(), 2.0);
}
