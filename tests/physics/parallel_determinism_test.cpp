// The parallel loops of physics (assembly, candidate pairs, proximity, CCD, impacts between
// meshes, triangle intersections) give bit-identical results with 1, 2 and 3 threads, on a
// crumpled sheet folded through itself that yields thousands of pairs and some impacts.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <random>

#include <tbb/global_control.h>

#include "loom/physics/assembly.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/impacts.hpp"
#include "loom/physics/collision/proximity.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;
namespace col = loom::physics::collision;

namespace {

const int kThreadCounts[] = {1, 2, 3};
// Few boxes for tightening each time of impact: the test has hundreds of impacts, and the
// default budget (20000 boxes each) would make it a slow test without testing more.
const col::CcdParams kCcd = [] {
  col::CcdParams p;
  p.toi_boxes = 20;
  return p;
}();

// Bitwise equality of two double arrays (NaN-safe, -0 differs from +0).
bool same_bits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }
template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && same_bits(a.data(), b.data(), a.size());
}

// A 20 x 20 sheet crumpled into a 0.3 m cube: vertices of far-apart faces come close.
State crumpled_sheet(std::mt19937_64& rng) {
  Material m;
  m.bending = 1e-3;
  State s = loom::test::sheet_state(20, 20, 1.0, 1.0, m);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int i = 0; i < s.num_vertices(); ++i) {
    const double u = s.x(i, 0), v = s.x(i, 1);
    s.x.row(i) << 0.3 * u + 0.01 * d(rng), 0.3 * v + 0.01 * d(rng), 0.05 * std::sin(9 * u) * std::cos(7 * v) + 0.01 * d(rng);
  }
  for (int i = 0; i < s.num_vertices(); ++i)
    for (int c = 0; c < 3; ++c) s.v(i, c) = d(rng);
  return s;
}

struct Outputs {
  AssemblyResult assembly;
  Eigen::VectorXd matrix_values;
  col::CandidatePairs candidates;
  std::vector<col::ProximityPair> proximity;
  std::vector<col::Impact> impacts, impacts_between;
  std::vector<std::array<int, 2>> self_intersections, intersections;
};

Outputs compute(const State& s, const Eigen::MatrixXd& x1) {
  Outputs o;
  AssemblyOptions opt;
  opt.mass_scale = 1.0, opt.elastic_hv_scale = 0.5;
  SystemMatrix M;
  assemble(s, ExternalForces{}, opt, &M, o.assembly);
  o.matrix_values = Eigen::Map<const Eigen::VectorXd>(M.matrix().valuePtr(), M.matrix().nonZeros());
  const Eigen::MatrixXd x0 = s.x;
  col::SweptMesh mesh(Eigen::MatrixXi(s.faces), s.num_vertices());
  o.proximity = col::self_proximity(mesh, x0, 0.01);
  // the shipped defaults too: interior pairs only, with the edge-pair normal test
  const std::vector<col::ProximityPair> filtered = col::self_proximity(mesh, x0, 0.01, true, 0.5);
  o.proximity.insert(o.proximity.end(), filtered.begin(), filtered.end());
  o.candidates = col::self_candidate_pairs(mesh);
  o.impacts = col::self_impacts(mesh, x0, x1, kCcd);
  o.self_intersections = col::self_intersecting_face_pairs(mesh, x1);
  // A second mesh: the same sheet shifted sideways by most of its size, so the two overlap in
  // a strip, and moving down through the first.
  col::SweptMesh other(Eigen::MatrixXi(s.faces), s.num_vertices());
  Eigen::MatrixXd y0 = x0, y1 = x1;
  y0.col(0).array() += 0.25, y1.col(0).array() += 0.25;
  y0.col(2).array() += 0.004, y1.col(2).array() -= 0.004;
  o.impacts_between = col::impacts_between(mesh, x0, x1, other, y0, y1, kCcd);
  o.intersections = col::intersecting_face_pairs(mesh, x1, other, y1);
  return o;
}

void expect_same(const Outputs& a, const Outputs& b, int threads) {
  SCOPED_TRACE(std::to_string(threads) + " threads against 1");
  EXPECT_TRUE(same_bits(a.assembly.force, b.assembly.force));
  EXPECT_TRUE(same_bits(a.assembly.hv, b.assembly.hv));
  EXPECT_TRUE(same_bits(a.matrix_values, b.matrix_values));
  EXPECT_TRUE(same_bits(&a.assembly.stretching_energy, &b.assembly.stretching_energy, 1));
  EXPECT_TRUE(same_bits(&a.assembly.bending_energy, &b.assembly.bending_energy, 1));
  EXPECT_EQ(a.candidates.vertex_face, b.candidates.vertex_face);
  EXPECT_EQ(a.candidates.edge_edge, b.candidates.edge_edge);
  ASSERT_EQ(a.proximity.size(), b.proximity.size());
  for (std::size_t k = 0; k < a.proximity.size(); ++k) {
    EXPECT_EQ(a.proximity[k].vertices, b.proximity[k].vertices) << "pair " << k;
    EXPECT_TRUE(same_bits(a.proximity[k].weights.data(), b.proximity[k].weights.data(), 4)) << "pair " << k;
    EXPECT_TRUE(same_bits(a.proximity[k].normal, b.proximity[k].normal)) << "pair " << k;
  }
  for (const auto* list : {&a.impacts, &a.impacts_between}) {
    const auto& other = list == &a.impacts ? b.impacts : b.impacts_between;
    ASSERT_EQ(list->size(), other.size());
    for (std::size_t k = 0; k < list->size(); ++k) {
      EXPECT_EQ((*list)[k].vertices, other[k].vertices) << "impact " << k;
      EXPECT_EQ((*list)[k].second_mesh, other[k].second_mesh) << "impact " << k;
      EXPECT_TRUE(same_bits(&(*list)[k].toi, &other[k].toi, 1)) << "impact " << k;
      EXPECT_TRUE(same_bits((*list)[k].weights.data(), other[k].weights.data(), 4)) << "impact " << k;
    }
  }
  EXPECT_EQ(a.self_intersections, b.self_intersections);
  EXPECT_EQ(a.intersections, b.intersections);
}

}  // namespace

TEST(ParallelDeterminism, PhysicsResultsDoNotDependOnTheThreadCount) {
  const std::uint64_t seed = loom::test::test_seed(1212);
  std::cout << "seed " << seed << "\n";
  std::mt19937_64 rng(seed);
  const State s = crumpled_sheet(rng);
  std::uniform_real_distribution<double> d(-1, 1);
  Eigen::MatrixXd x1 = s.x;  // a step that crumples it further, through itself
  for (int i = 0; i < x1.rows(); ++i) x1.row(i) += 0.015 * Eigen::RowVector3d(d(rng), d(rng), d(rng));

  Outputs one;
  const auto t0 = std::chrono::steady_clock::now();
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = compute(s, x1);
  }
  std::cout << "one thread: " << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s, "
            << one.candidates.edge_edge.size() << " edge-edge candidates, " << one.proximity.size() << " proximity pairs, "
            << one.impacts.size() << " + " << one.impacts_between.size() << " impacts, " << one.self_intersections.size()
            << " + " << one.intersections.size() << " crossings\n";
  // The case is not trivial: thousands of candidates, proximity pairs, impacts and crossings.
  EXPECT_GT(one.candidates.edge_edge.size(), 1000u);
  EXPECT_GT(one.proximity.size(), 100u);
  EXPECT_GT(one.impacts.size(), 20u);
  EXPECT_GT(one.impacts_between.size(), 20u);
  EXPECT_GT(one.self_intersections.size(), 5u);
  EXPECT_GT(one.assembly.force.norm(), 0.0);
  for (int threads : kThreadCounts) {
    if (threads == 1) continue;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    expect_same(one, compute(s, x1), threads);
  }
}
