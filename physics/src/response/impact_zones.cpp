#include "loom/physics/response/impact_zones.hpp"

#include <algorithm>
#include <map>
#include <chrono>
#include <memory>
#include <numeric>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/impacts.hpp"
#include "loom/physics/response/separation.hpp"

namespace loom::physics::response {

namespace {

using Vec3 = Eigen::Vector3d;

// Turns a CCD impact into an impact-zone constraint; the obstacle participants' end-of-step
// contribution becomes the constant `fixed`. pos(k, t) gives participant k's position at time t
// of the step. The normal `n` is given for cloth-obstacle impacts (obstacle_normal); for
// cloth-cloth ones it is the plane normal at the time of impact from the collision module (or
// the separation direction where that degenerates), oriented so the separation Σ w x at the
// start of the step lies on its positive side.
template <class Pos>
Impact make_impact(const collision::Impact& c, const std::array<int, 4>& cloth, const Pos& pos, bool self,
                   const Vec3* obstacle_n = nullptr) {
  Impact im;
  im.toi = c.toi;
  im.self = self;
  Vec3 n;
  if (obstacle_n) {
    n = *obstacle_n;
  } else {
    Vec3 sep0 = Vec3::Zero(), sept = Vec3::Zero();
    for (int k = 0; k < 4; ++k) {
      sep0 += c.weights[k] * pos(k, 0.0);
      sept += c.weights[k] * pos(k, c.toi);
    }
    n = c.normal;
    if (!n.allFinite() || !(n.norm() > 0.5)) n = sep0.norm() > 0 ? sep0 : (sept.norm() > 0 ? sept : Vec3(Vec3::UnitZ()));
    n.normalize();
    double side = n.dot(sep0);
    if (side == 0.0) side = n.dot(sept);
    if (side < 0) n = -n;
  }
  im.n = n;
  for (int k = 0; k < 4; ++k) {
    im.w[k] = c.weights[k];
    im.cloth[k] = cloth[k];
    if (cloth[k] < 0) im.fixed += c.weights[k] * n.dot(pos(k, 1.0));
  }
  return im;
}

// The outward normal of the obstacle feature a cloth-obstacle impact hit, at the end of the step
// (where its constraint holds): an obstacle face's normal; an obstacle edge's normal; an
// obstacle vertex's normal, negated (Σ w x = obstacle vertex - cloth point is then positive
// outside). Always the obstacle's, as in collision::obstacle_proximity. Zero when degenerate.
template <class Pos>
Vec3 obstacle_normal(const collision::Impact& c, const collision::ObstacleSurface& surface, const Pos& pos) {
  const bool vertex_is_obstacle = c.second_mesh[0];
  if (c.kind == collision::Impact::Kind::VertexFace && !vertex_is_obstacle) {
    const Vec3 n = (pos(2, 1.0) - pos(1, 1.0)).cross(pos(3, 1.0) - pos(1, 1.0));
    return n.norm() > 0 ? Vec3(n.normalized()) : Vec3::Zero();
  }
  if (c.kind == collision::Impact::Kind::VertexFace) return -surface.vertex_normal(c.vertices[0]);
  return surface.edge_normal(c.vertices[2], c.vertices[3]);
}

Vec3 lerp(const MatX3& a, const MatX3& b, int i, double t) {
  return (1 - t) * a.row(i).transpose() + t * b.row(i).transpose();
}

}  // namespace

std::vector<Impact> find_impacts(const MatX3& x0, const MatX3& x, const MatX3i& faces,
                                 const std::vector<ObstacleStep>& obstacles, bool self_collisions,
                                 const collision::CcdParams& ccd, collision::SweptMesh* cloth_mesh,
                                 const std::vector<std::uint8_t>* active, const std::vector<int>* cloth_of) {
  if (cloth_of && static_cast<int>(cloth_of->size()) != x.rows())
    throw Error("find_impacts: " + std::to_string(cloth_of->size()) + " cloth_of entries for " +
                std::to_string(x.rows()) + " vertices");
  std::vector<Impact> out;
  const Eigen::MatrixXd cx0 = x0, cx1 = x;
  std::unique_ptr<collision::SweptMesh> own_cloth;
  if (!cloth_mesh) {
    own_cloth = std::make_unique<collision::SweptMesh>(Eigen::MatrixXi(faces), static_cast<int>(x.rows()));
    cloth_mesh = own_cloth.get();
  }
  collision::SweptMesh& cm = *cloth_mesh;
  if (self_collisions || cloth_of) {
    for (const collision::Impact& c :
         collision::self_impacts(cm, cx0, cx1, ccd, active, self_collisions ? nullptr : cloth_of)) {
      auto pos = [&](int k, double t) { return lerp(x0, x, c.vertices[k], t); };
      out.push_back(make_impact(c, c.vertices, pos, true));
    }
  }
  for (const ObstacleStep& o : obstacles) {
    std::unique_ptr<collision::SweptMesh> own_mesh;
    std::unique_ptr<collision::ObstacleSurface> own_surface;
    collision::SweptMesh* om = o.mesh;
    collision::ObstacleSurface* surface = o.surface;
    if (!om) {
      own_mesh = std::make_unique<collision::SweptMesh>(Eigen::MatrixXi(o.faces), static_cast<int>(o.x0.rows()));
      om = own_mesh.get();
    }
    if (!surface) {
      own_surface = std::make_unique<collision::ObstacleSurface>(o.faces, static_cast<int>(o.x0.rows()));
      surface = own_surface.get();
    }
    surface->update(o.x1);
    for (const collision::Impact& c :
         collision::impacts_between(cm, cx0, cx1, *om, Eigen::MatrixXd(o.x0), Eigen::MatrixXd(o.x1), ccd, active)) {
      std::array<int, 4> cloth;
      for (int k = 0; k < 4; ++k) cloth[k] = c.second_mesh[k] ? -1 : c.vertices[k];
      auto pos = [&](int k, double t) {
        return c.second_mesh[k] ? lerp(o.x0, o.x1, c.vertices[k], t) : lerp(x0, x, c.vertices[k], t);
      };
      const Vec3 n = obstacle_normal(c, *surface, pos);
      out.push_back(make_impact(c, cloth, pos, false, n.squaredNorm() > 0 ? &n : nullptr));
    }
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int find_root(std::vector<int>& p, int i) {
  while (p[i] != i) i = p[i] = p[p[i]];
  return i;
}

}  // namespace

ImpactZoneReport resolve_impacts(State& s, const std::vector<ObstacleStep>& obstacles, double dt,
                                 const CollisionParams& cp, const ConstraintSolverParams& solver,
                                 const collision::CcdParams& ccd, collision::SweptMesh* cached_mesh,
                                 const std::vector<int>* cloth_of) {
  ImpactZoneReport rep;
  const int n = s.num_vertices();
  const MatX3 predicted = s.x;
  std::vector<Impact> all;           // every impact found so far (constraints accumulate)
  std::vector<int> zone_of(n);       // union-find over cloth vertices
  std::iota(zone_of.begin(), zone_of.end(), 0);
  std::vector<char> in_zone(n, 0);
  auto is_free = [&](int v) { return v >= 0 && !s.pinned[v]; };
  std::unique_ptr<collision::SweptMesh> own_mesh;
  if (!cached_mesh) own_mesh = std::make_unique<collision::SweptMesh>(Eigen::MatrixXi(s.faces), n);
  collision::SweptMesh& cloth_mesh = cached_mesh ? *cached_mesh : *own_mesh;  // refitted every round
  // Vertices whose trajectory may have changed since the last detection: those the last round's
  // zone solves moved, and those of the last round's impacts. A pair with none of them has the
  // trajectories the last detection found free of impacts, so later rounds skip it.
  std::vector<std::uint8_t> moved(n, 0);

  int failed_rounds = 0;  // consecutive rounds with a zone solve that left its primitives crossing
  for (int round = 0; round < cp.impact_zone_rounds; ++round) {
    // After the first round only pairs with a vertex the last solve moved can have changed.
    auto t0 = Clock::now();
    std::vector<Impact> found = find_impacts(s.x0, s.x, s.faces, obstacles, cp.self_collisions, ccd, &cloth_mesh,
                                             round > 0 ? &moved : nullptr, cloth_of);
    rep.seconds_detection += seconds_since(t0);
    rep.rounds = round + 1;
    if (found.empty()) {
      rep.converged = true;
      break;
    }
    rep.converged = false;
    rep.impacts += static_cast<int>(found.size());
    std::fill(moved.begin(), moved.end(), 0);
    for (const Impact& im : found) {
      rep.self_impacts += im.self;
      if (im.self && cloth_of) {
        bool between = false;
        for (int k = 1; k < 4; ++k) between |= (*cloth_of)[im.cloth[k]] != (*cloth_of)[im.cloth[0]];
        rep.between_impacts += between;
      }
      for (int v : im.cloth)
        if (v >= 0) moved[v] = 1;
    }
    for (Impact& im : found) {
      int first = -1;
      for (int k = 0; k < 4; ++k) {
        if (!is_free(im.cloth[k])) continue;
        in_zone[im.cloth[k]] = 1;
        if (first < 0) first = im.cloth[k];
        else zone_of[find_root(zone_of, im.cloth[k])] = find_root(zone_of, first);
      }
      if (first < 0) ++rep.unsolvable;
      all.push_back(im);
    }
    // Zones: roots in increasing vertex order (reproducible), each with its vertices and impacts.
    // Each zone's constraints (n · Σ w x_cloth >= δ - fixed) in the shared least-motion problem
    // of physics/response/separation.hpp; zones keyed by their root vertex (reproducible order).
    std::map<int, std::vector<SeparationConstraint>> zone_constraints;
    for (const Impact& im : all)
      for (int k = 0; k < 4; ++k)
        if (is_free(im.cloth[k])) {
          SeparationConstraint c;
          for (int j = 0; j < 4; ++j) c.cloth[j] = im.cloth[j], c.w[j] = im.w[j];
          c.n = im.n;
          c.offset = -im.fixed;
          zone_constraints[find_root(zone_of, im.cloth[k])].push_back(c);
          break;
        }
    rep.zones = static_cast<int>(zone_constraints.size());
    const SeparationCloth cloth{&s.x, &s.u, &s.faces, &s.mass, &s.pinned};
    double round_violation = 0;
    for (const auto& [root, cons] : zone_constraints) {
      SeparationProblem problem(cons, cloth, predicted, cp.projection_thickness);
      const std::vector<int>& verts = problem.vertices();
      Eigen::VectorXd z(3 * verts.size());
      for (std::size_t i = 0; i < verts.size(); ++i) z.segment<3>(3 * i) = s.x.row(verts[i]).transpose();
      const auto t1 = Clock::now();
      ConstraintReport cr = solve_augmented_lagrangian(problem, z, solver);
      rep.seconds_solve += seconds_since(t1);
      rep.solver_iterations += cr.inner_iterations;
      round_violation = std::max(round_violation, cr.violation);
      if (cr.violation > rep.worst_violation && cr.worst_constraint >= 0) {
        rep.worst_violation = cr.violation;
        for (int v : cons[cr.worst_constraint].cloth)
          if (v >= 0) {
            rep.worst_vertex = v;
            break;
          }
      }
      for (std::size_t i = 0; i < verts.size(); ++i) {
        if (s.x.row(verts[i]) != z.segment<3>(3 * i).transpose()) moved[verts[i]] = 1;
        s.x.row(verts[i]) = z.segment<3>(3 * i).transpose();
      }
    }
    failed_rounds = round_violation > cp.projection_thickness ? failed_rounds + 1 : 0;
    if (failed_rounds >= cp.impact_zone_failed_rounds) {
      rep.failed_solves = true;
      break;
    }
  }
  if (!rep.converged) {  // the last round's solve may have cleared the trajectories: look again
    const auto t0 = Clock::now();
    const std::vector<Impact> left =
        find_impacts(s.x0, s.x, s.faces, obstacles, cp.self_collisions, ccd, &cloth_mesh, &moved, cloth_of);
    rep.converged = left.empty();
    if (!rep.converged)  // name where it still collides
      for (int v : left.front().cloth)
        if (v >= 0) {
          rep.impact_vertex = v;
          break;
        }
    rep.seconds_detection += seconds_since(t0);
  }
  // Velocities follow the position changes (METHOD.md §4, step 5).
  for (int v = 0; v < n; ++v)
    if (in_zone[v]) {
      s.v.row(v) += (s.x.row(v) - predicted.row(v)) / dt;
      rep.max_displacement = std::max(rep.max_displacement, (s.x.row(v) - predicted.row(v)).norm());
    }
  return rep;
}

}  // namespace loom::physics::response
