#include "loom/physics/response/impact_zones.hpp"

#include <algorithm>
#include <map>
#include <numeric>

#include <Eigen/Geometry>

#include "loom/physics/collision/bvh.hpp"

namespace loom::physics::response {

namespace {

using Vec3 = Eigen::Vector3d;

// A participant's position on its trajectory: cloth (x0 -> x) or obstacle (o.x0 -> o.x1).
struct Track {
  const MatX3* a;
  const MatX3* b;
  Vec3 at(int i, double t) const { return (1 - t) * a->row(i).transpose() + t * b->row(i).transpose(); }
  Vec3 end(int i) const { return b->row(i).transpose(); }
  Vec3 start(int i) const { return a->row(i).transpose(); }
};

// Orients n so the separation Σ w x at the start of the step lies on its positive side; when the
// start separation is zero along n, the separation at the time of impact decides.
void orient(Vec3& n, const Vec3& sep_start, const Vec3& sep_toi) {
  double s = n.dot(sep_start);
  if (s == 0.0) s = n.dot(sep_toi);
  if (s < 0) n = -n;
}

// A unit vector normal to `d` (for the degenerate cases where no geometric normal exists).
Vec3 any_normal(const Vec3& d) {
  Vec3 a = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return d.cross(a).normalized();
}

struct Participant {
  const Track* track;
  int index;    // row in its track
  int cloth;    // cloth vertex or -1
};

// Builds the impact of 3 or 4 participants with weights w, normal from the geometry at toi.
Impact make_impact(const std::array<Participant, 4>& p, const std::array<double, 4>& w, double toi,
                   const Vec3& geometric_normal, bool self) {
  Impact im;
  im.toi = toi;
  im.self = self;
  Vec3 sep0 = Vec3::Zero(), sept = Vec3::Zero();
  for (int k = 0; k < 4; ++k) {
    sep0 += w[k] * p[k].track->start(p[k].index);
    sept += w[k] * p[k].track->at(p[k].index, toi);
  }
  Vec3 n = geometric_normal;
  if (!(n.norm() > 1e-300) || !n.allFinite()) n = sep0.norm() > 0 ? sep0 : (sept.norm() > 0 ? sept : Vec3::UnitZ());
  n.normalize();
  orient(n, sep0, sept);
  im.n = n;
  for (int k = 0; k < 4; ++k) {
    im.w[k] = w[k];
    im.cloth[k] = p[k].cloth;
    if (p[k].cloth < 0) im.fixed += w[k] * n.dot(p[k].track->end(p[k].index));
  }
  return im;
}

Impact vertex_face_impact(const Participant& v, const std::array<Participant, 3>& f, const collision::CcdResult& r,
                          bool self) {
  const double b1 = r.u, b2 = r.v, b0 = 1 - r.u - r.v;
  double t = r.toi;
  Vec3 a = f[0].track->at(f[0].index, t), b = f[1].track->at(f[1].index, t), c = f[2].track->at(f[2].index, t);
  Vec3 n = (b - a).cross(c - a);
  return make_impact({v, f[0], f[1], f[2]}, {1.0, -b0, -b1, -b2}, t, n, self);
}

Impact edge_edge_impact(const std::array<Participant, 2>& ea, const std::array<Participant, 2>& eb,
                        const collision::CcdResult& r, bool self) {
  double t = r.toi;
  Vec3 a0 = ea[0].track->at(ea[0].index, t), a1 = ea[1].track->at(ea[1].index, t);
  Vec3 b0 = eb[0].track->at(eb[0].index, t), b1 = eb[1].track->at(eb[1].index, t);
  Vec3 n = (a1 - a0).cross(b1 - b0);
  if (n.norm() <= 1e-12 * (a1 - a0).norm() * (b1 - b0).norm()) {  // parallel edges
    Vec3 d = (1 - r.u) * a0 + r.u * a1 - ((1 - r.v) * b0 + r.v * b1);
    n = d.norm() > 0 ? Vec3(d) : any_normal(a1 - a0);
  }
  return make_impact({ea[0], ea[1], eb[0], eb[1]}, {1 - r.u, r.u, -(1 - r.v), -r.v}, t, n, self);
}

Eigen::MatrixXd dense(const MatX3& m) { return Eigen::MatrixXd(m); }
Eigen::MatrixXi dense(const MatX3i& m) { return Eigen::MatrixXi(m); }

}  // namespace

std::vector<Impact> find_impacts(const MatX3& x0, const MatX3& x, const MatX3i& faces,
                                 const std::vector<ObstacleStep>& obstacles, bool self_collisions,
                                 const collision::CcdParams& ccd) {
  std::vector<Impact> out;
  const Track cloth{&x0, &x};
  const Eigen::MatrixXd cx0 = dense(x0), cx1 = dense(x);
  collision::SweptMesh cm(dense(faces), static_cast<int>(x.rows()));
  cm.update(cx0, cx1, 0.0);
  auto cp = [&](int i) { return Participant{&cloth, i, i}; };
  auto face_of = [](const MatX3i& f, int i, auto&& part) {
    return std::array<Participant, 3>{part(f(i, 0)), part(f(i, 1)), part(f(i, 2))};
  };

  if (self_collisions) {
    collision::CandidatePairs pairs = collision::self_candidate_pairs(cm);
    for (const auto& [vi, fi] : pairs.vertex_face) {
      collision::CcdResult r = collision::vertex_face_ccd(cx0, cx1, vi, {faces(fi, 0), faces(fi, 1), faces(fi, 2)}, ccd);
      if (r.hit) out.push_back(vertex_face_impact(cp(vi), face_of(faces, fi, cp), r, true));
    }
    for (const auto& [ei, ej] : pairs.edge_edge) {
      const auto& a = cm.edges()[ei];
      const auto& b = cm.edges()[ej];
      collision::CcdResult r = collision::edge_edge_ccd(cx0, cx1, a, b, ccd);
      if (r.hit) out.push_back(edge_edge_impact({cp(a[0]), cp(a[1])}, {cp(b[0]), cp(b[1])}, r, true));
    }
  }

  for (const ObstacleStep& o : obstacles) {
    const Track obs{&o.x0, &o.x1};
    const Eigen::MatrixXd ox0 = dense(o.x0), ox1 = dense(o.x1);
    collision::SweptMesh om(dense(o.faces), static_cast<int>(o.x0.rows()));
    om.update(ox0, ox1, 0.0);
    auto op = [&](int i) { return Participant{&obs, i, -1}; };
    collision::CandidatePairs pairs = collision::candidate_pairs(cm, om);
    for (const auto& [vi, fi] : pairs.vertex_face) {  // cloth vertex, obstacle face
      const auto f = face_of(o.faces, fi, op);
      collision::CcdResult r = collision::vertex_face_ccd(
          cloth.start(vi), obs.start(o.faces(fi, 0)), obs.start(o.faces(fi, 1)), obs.start(o.faces(fi, 2)),
          cloth.end(vi), obs.end(o.faces(fi, 0)), obs.end(o.faces(fi, 1)), obs.end(o.faces(fi, 2)), ccd);
      if (r.hit) out.push_back(vertex_face_impact(cp(vi), f, r, false));
    }
    for (const auto& [fi, vi] : pairs.face_vertex) {  // cloth face, obstacle vertex
      const auto f = face_of(faces, fi, cp);
      collision::CcdResult r = collision::vertex_face_ccd(
          obs.start(vi), cloth.start(faces(fi, 0)), cloth.start(faces(fi, 1)), cloth.start(faces(fi, 2)),
          obs.end(vi), cloth.end(faces(fi, 0)), cloth.end(faces(fi, 1)), cloth.end(faces(fi, 2)), ccd);
      if (r.hit) out.push_back(vertex_face_impact(op(vi), f, r, false));
    }
    for (const auto& [ei, ej] : pairs.edge_edge) {
      const auto& a = cm.edges()[ei];
      const auto& b = om.edges()[ej];
      collision::CcdResult r = collision::edge_edge_ccd(cloth.start(a[0]), cloth.start(a[1]), obs.start(b[0]),
                                                        obs.start(b[1]), cloth.end(a[0]), cloth.end(a[1]),
                                                        obs.end(b[0]), obs.end(b[1]), ccd);
      if (r.hit) out.push_back(edge_edge_impact({cp(a[0]), cp(a[1])}, {op(b[0]), op(b[1])}, r, false));
    }
  }
  return out;
}

namespace {

// One zone's least-motion problem (METHOD.md §5): variables are the zone's free vertices.
class ZoneProblem : public ConstrainedProblem {
 public:
  ZoneProblem(const std::vector<int>& verts, const std::vector<const Impact*>& impacts, const State& s,
              const MatX3& target, double delta)
      : verts_(verts), impacts_(impacts), delta_(delta) {
    double mean = 0;
    for (int v : verts) mean += s.mass[v];
    mean /= verts.size();
    for (int i = 0; i < static_cast<int>(verts.size()); ++i) {
      local_[verts[i]] = i;
      weight_.push_back(mean > 0 ? s.mass[verts[i]] / mean : 1.0);
      target_.push_back(target.row(verts[i]).transpose());
    }
    // Participants that are cloth vertices outside the zone's free set (pins) act as fixed.
    for (const Impact* im : impacts) {
      double fixed = im->fixed;
      for (int k = 0; k < 4; ++k)
        if (im->cloth[k] >= 0 && !local_.count(im->cloth[k])) fixed += im->w[k] * im->n.dot(target.row(im->cloth[k]).transpose());
      fixed_.push_back(fixed);
    }
  }
  int num_variables() const override { return 3 * static_cast<int>(verts_.size()); }
  int num_constraints() const override { return static_cast<int>(impacts_.size()); }
  double objective(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    double f = 0;
    g.resize(x.size());
    for (std::size_t i = 0; i < verts_.size(); ++i) {
      Vec3 d = x.segment<3>(3 * i) - target_[i];
      f += 0.5 * weight_[i] * d.squaredNorm();
      g.segment<3>(3 * i) = weight_[i] * d;
    }
    return f;
  }
  // g_j = δ - n · Σ w x  (feasible when <= 0)
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g, std::vector<SparseGradient>* grads) const override {
    g.resize(static_cast<int>(impacts_.size()));
    if (grads) grads->assign(impacts_.size(), SparseGradient{});
    for (std::size_t j = 0; j < impacts_.size(); ++j) {
      const Impact& im = *impacts_[j];
      double s = fixed_[j];
      for (int k = 0; k < 4; ++k) {
        if (im.cloth[k] < 0) continue;
        auto it = local_.find(im.cloth[k]);
        if (it == local_.end()) continue;
        s += im.w[k] * im.n.dot(x.segment<3>(3 * it->second));
        if (grads)
          for (int d = 0; d < 3; ++d) (*grads)[j].add(3 * it->second + d, -im.w[k] * im.n[d]);
      }
      g[j] = delta_ - s;
    }
  }

 private:
  std::vector<int> verts_;
  std::vector<const Impact*> impacts_;
  double delta_;
  std::map<int, int> local_;
  std::vector<double> weight_;
  std::vector<Vec3> target_;
  std::vector<double> fixed_;
};

int find_root(std::vector<int>& p, int i) {
  while (p[i] != i) i = p[i] = p[p[i]];
  return i;
}

}  // namespace

ImpactZoneReport resolve_impacts(State& s, const std::vector<ObstacleStep>& obstacles, double dt,
                                 const CollisionParams& cp, const ConstraintSolverParams& solver,
                                 const collision::CcdParams& ccd) {
  ImpactZoneReport rep;
  const int n = s.num_vertices();
  const MatX3 predicted = s.x;
  std::vector<Impact> all;           // every impact found so far (constraints accumulate)
  std::vector<int> zone_of(n);       // union-find over cloth vertices
  std::iota(zone_of.begin(), zone_of.end(), 0);
  std::vector<char> in_zone(n, 0);
  auto is_free = [&](int v) { return v >= 0 && !s.pinned[v]; };

  for (int round = 0; round < cp.impact_zone_rounds; ++round) {
    std::vector<Impact> found = find_impacts(s.x0, s.x, s.faces, obstacles, cp.self_collisions, ccd);
    rep.rounds = round + 1;
    if (found.empty()) {
      rep.converged = true;
      break;
    }
    rep.converged = false;
    rep.impacts += static_cast<int>(found.size());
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
    std::map<int, std::vector<int>> zone_verts;
    for (int v = 0; v < n; ++v)
      if (in_zone[v]) zone_verts[find_root(zone_of, v)].push_back(v);
    std::map<int, std::vector<const Impact*>> zone_impacts;
    for (const Impact& im : all)
      for (int k = 0; k < 4; ++k)
        if (is_free(im.cloth[k])) {
          zone_impacts[find_root(zone_of, im.cloth[k])].push_back(&im);
          break;
        }
    rep.zones = static_cast<int>(zone_verts.size());
    for (const auto& [root, verts] : zone_verts) {
      auto it = zone_impacts.find(root);
      if (it == zone_impacts.end()) continue;
      ZoneProblem problem(verts, it->second, s, predicted, cp.projection_thickness);
      Eigen::VectorXd z(3 * verts.size());
      for (std::size_t i = 0; i < verts.size(); ++i) z.segment<3>(3 * i) = s.x.row(verts[i]).transpose();
      ConstraintReport cr = solve_augmented_lagrangian(problem, z, solver);
      rep.solver_iterations += cr.inner_iterations;
      rep.worst_violation = std::max(rep.worst_violation, cr.violation);
      for (std::size_t i = 0; i < verts.size(); ++i) s.x.row(verts[i]) = z.segment<3>(3 * i).transpose();
    }
  }
  if (!rep.converged) {  // the last round's solve may have cleared the trajectories: look again
    rep.converged = find_impacts(s.x0, s.x, s.faces, obstacles, cp.self_collisions, ccd).empty();
  }
  // Velocities follow the position changes (METHOD.md §4, step 5).
  for (int v = 0; v < n; ++v)
    if (in_zone[v]) s.v.row(v) += (s.x.row(v) - predicted.row(v)) / dt;
  return rep;
}

}  // namespace loom::physics::response
