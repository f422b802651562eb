#include "loom/physics/response/separation.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <map>
#include <string>

#include <Eigen/Geometry>

#include "loom/core/errors.hpp"
#include "loom/physics/collision/bvh.hpp"
#include "loom/physics/collision/triangle_intersection.hpp"

namespace loom::physics::response {

namespace {

using Vec3 = Eigen::Vector3d;
using core::MatX3;
using core::MatX3i;

Vec3 row(const MatX3& x, int i) { return x.row(i).transpose(); }

Vec3 unit_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

// Barycentric weights of p's projection onto the plane of (a, b, c); `inside` when all >= 0.
bool project_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, std::array<double, 3>& w) {
  const Vec3 e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = d.dot(e0), d21 = d.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0)) return false;
  const double v = (d11 * d20 - d01 * d21) / den, t = (d00 * d21 - d01 * d20) / den;
  w = {1 - v - t, v, t};
  return w[0] >= 0 && w[1] >= 0 && w[2] >= 0;
}

SeparationConstraint make(const std::vector<std::pair<int, double>>& terms, const Vec3& n, double offset) {
  SeparationConstraint c;
  for (std::size_t k = 0; k < terms.size(); ++k) c.cloth[k] = terms[k].first, c.w[k] = terms[k].second;
  c.n = n;
  c.offset = offset;
  return c;
}

// Area-weighted outward vertex normals of an obstacle.
MatX3 vertex_normals(const SeparationObstacle& o) {
  MatX3 n = MatX3::Zero(o.x.rows(), 3);
  for (int f = 0; f < o.faces.rows(); ++f) {
    const Vec3 a = row(o.x, o.faces(f, 0)), b = row(o.x, o.faces(f, 1)), c = row(o.x, o.faces(f, 2));
    const Vec3 an = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) n.row(o.faces(f, k)) += an.transpose();
  }
  for (int i = 0; i < n.rows(); ++i)
    if (n.row(i).norm() > 0) n.row(i).normalize();
  return n;
}

Eigen::Vector2d centroid_u(const core::MatX2& u, const MatX3i& faces, int f) {
  return (u.row(faces(f, 0)) + u.row(faces(f, 1)) + u.row(faces(f, 2))).transpose() / 3.0;
}
Vec3 centroid_x(const MatX3& x, const MatX3i& faces, int f) {
  return (row(x, faces(f, 0)) + row(x, faces(f, 1)) + row(x, faces(f, 2))) / 3.0;
}
Vec3 face_normal(const MatX3& x, const MatX3i& faces, int f) {
  return unit_normal(row(x, faces(f, 0)), row(x, faces(f, 1)), row(x, faces(f, 2)));
}

double sign_of(double s) { return s > 0 ? 1.0 : (s < 0 ? -1.0 : 0.0); }

Eigen::MatrixXd dense(const MatX3& m) { return Eigen::MatrixXd(m); }

}  // namespace

SeparationProblem::SeparationProblem(const std::vector<SeparationConstraint>& cons, const SeparationCloth& cloth,
                                     const MatX3& target, double delta)
    : cons_(cons), delta_(delta) {
  for (const SeparationConstraint& c : cons)
    for (int v : c.cloth)
      if (v >= 0 && !(*cloth.pinned)[v] && !local_.count(v)) local_[v] = 0;
  double mean = 0;
  for (auto& [v, i] : local_) {  // map order: increasing vertex (reproducible)
    i = static_cast<int>(verts_.size());
    verts_.push_back(v);
    mean += (*cloth.mass)[v];
  }
  if (!verts_.empty()) mean /= verts_.size();
  for (int v : verts_) {
    weight_.push_back(mean > 0 ? (*cloth.mass)[v] / mean : 1.0);
    target_.push_back(row(target, v));
  }
  for (const SeparationConstraint& c : cons) {  // pinned participants are constants
    double fixed = c.offset;
    for (int k = 0; k < 6; ++k)
      if (c.cloth[k] >= 0 && !local_.count(c.cloth[k])) fixed -= c.w[k] * c.n.dot(row(*cloth.x, c.cloth[k]));
    fixed_.push_back(fixed);
  }
}

// Σ (m_i/m̄) |x_i - x̃_i|²/2
double SeparationProblem::objective(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  double f = 0;
  g.resize(x.size());
  for (std::size_t i = 0; i < verts_.size(); ++i) {
    const Vec3 d = x.segment<3>(3 * i) - target_[i];
    f += 0.5 * weight_[i] * d.squaredNorm();
    g.segment<3>(3 * i) = weight_[i] * d;
  }
  return f;
}

// g_j = δ + offset - n · Σ w x  (feasible when <= 0)
void SeparationProblem::constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g,
                                    std::vector<SparseGradient>* grads) const {
  g.resize(static_cast<int>(cons_.size()));
  if (grads) grads->assign(cons_.size(), SparseGradient{});
  for (std::size_t j = 0; j < cons_.size(); ++j) {
    const SeparationConstraint& c = cons_[j];
    double s = 0;
    for (int k = 0; k < 6; ++k) {
      auto it = c.cloth[k] >= 0 ? local_.find(c.cloth[k]) : local_.end();
      if (it == local_.end()) continue;
      s += c.w[k] * c.n.dot(x.segment<3>(3 * it->second));
      if (grads)
        for (int d = 0; d < 3; ++d) (*grads)[j].add(3 * it->second + d, -c.w[k] * c.n[d]);
    }
    g[j] = delta_ + fixed_[j] - s;
  }
}

std::vector<SeparationConstraint> obstacle_piercing_constraints(const MatX3& x, const MatX3i& faces, int f,
                                                                const SeparationObstacle& ob, const MatX3& vnormals,
                                                                int o, double delta) {
  std::vector<SeparationConstraint> out;
  const std::array<int, 3> cv{faces(f, 0), faces(f, 1), faces(f, 2)};
  const Vec3 a = row(x, cv[0]), b = row(x, cv[1]), c = row(x, cv[2]);
  std::array<double, 3> w;
  // Obstacle vertices piercing the cloth face: n_q · (Σ w x_cloth - q) >= δ.
  for (int k = 0; k < 3; ++k) {
    const int q = ob.faces(o, k);
    const Vec3 pq = row(ob.x, q), nq = row(vnormals, q);
    if (!project_barycentric(pq, a, b, c, w)) continue;
    if (nq.dot(w[0] * a + w[1] * b + w[2] * c - pq) >= delta) continue;
    out.push_back(make({{cv[0], w[0]}, {cv[1], w[1]}, {cv[2], w[2]}}, nq, nq.dot(pq)));
  }
  return out;
}

bool cloth_vertex_behind(const MatX3& x, int i, const SeparationObstacle& ob, int o, double delta, double& depth) {
  const Vec3 p0 = row(ob.x, ob.faces(o, 0)), p1 = row(ob.x, ob.faces(o, 1)), p2 = row(ob.x, ob.faces(o, 2));
  const Vec3 no = unit_normal(p0, p1, p2);
  std::array<double, 3> w;
  depth = no.dot(row(x, i) - p0);
  return no.norm() > 0 && depth < delta && project_barycentric(row(x, i), p0, p1, p2, w);
}

SeparationConstraint cloth_vertex_constraint(int i, const SeparationObstacle& ob, int o) {
  const Vec3 p0 = row(ob.x, ob.faces(o, 0));
  const Vec3 no = unit_normal(p0, row(ob.x, ob.faces(o, 1)), row(ob.x, ob.faces(o, 2)));
  return make({{i, 1.0}}, no, no.dot(p0));  // n_o · (x_i - p_o) >= δ
}

// Where segment [a, b] crosses the plane of (p, q, r): the parameter t along it.
double plane_crossing(const Vec3& a, const Vec3& b, const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 n = (q - p).cross(r - p);
  const double da = n.dot(a - p), db = n.dot(b - p);
  return da != db ? std::clamp(da / (da - db), 0.0, 1.0) : 0.5;
}

namespace {

Vec3 meeting_point(const MatX3& x, const MatX3i& faces, int f, int g) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const auto& [a, b] : {std::pair<int, int>{f, g}, std::pair<int, int>{g, f}}) {
    const Vec3 p = row(x, faces(b, 0)), q = row(x, faces(b, 1)), r = row(x, faces(b, 2));
    for (int k = 0; k < 3; ++k) {
      const Vec3 s0 = row(x, faces(a, k)), s1 = row(x, faces(a, (k + 1) % 3));
      if (!collision::segment_intersects_triangle(s0, s1, p, q, r)) continue;
      const double t = plane_crossing(s0, s1, p, q, r);
      sum += (1 - t) * s0 + t * s1;
      ++n;
    }
  }
  return n > 0 ? Vec3(sum / n) : centroid_x(x, faces, f);
}

Eigen::Vector2d material_point(const SeparationCloth& cloth, int f, const Vec3& p) {
  const MatX3& x = *cloth.x;
  const MatX3i& faces = *cloth.faces;
  std::array<double, 3> w;
  if (!project_barycentric(p, row(x, faces(f, 0)), row(x, faces(f, 1)), row(x, faces(f, 2)), w)) {
    // outside (or degenerate): clamp into the face; a degenerate face falls back to its centroid
    double sum = 0;
    for (double& wi : w) sum += (wi = std::max(wi, 0.0));
    if (!(sum > 0) || !std::isfinite(sum)) {
      if (!cloth.face_u) return centroid_u(*cloth.u, faces, f);
      w = {1.0 / 3, 1.0 / 3, 1.0 / 3};
    } else {
      for (double& wi : w) wi /= sum;
    }
  }
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  for (int k = 0; k < 3; ++k)
    u += w[k] * (cloth.face_u ? Eigen::Vector2d((*cloth.face_u)(f, 2 * k), (*cloth.face_u)(f, 2 * k + 1))
                              : Eigen::Vector2d(cloth.u->row(faces(f, k)).transpose()));
  return u;
}

template <class Pred>
void drop_if(std::vector<std::array<int, 2>>& pairs, Pred pred) {
  pairs.erase(std::remove_if(pairs.begin(), pairs.end(), pred), pairs.end());
}

// +1 when face f belongs on the positive side of face g's normal. With a lookup, from the
// pre-remesh mesh at the material points of both faces where they now meet: those two points
// are (nearly) the same world point now, and before the remesh one lay on one side of the other;
// the pre-remesh separation between them is short and mostly normal, so its sign along g's
// pre-remesh normal is reliable even when the layers are a millimetre apart. (Comparing the
// faces' centroids instead measures a long, mostly tangential offset along a normal that may
// tilt: the sign is then noise, neighbouring pairs disagree, and the least-motion problem turns
// infeasible.) Without a lookup, or when it fails, the current centroids decide.
double pair_side(const SeparationCloth& cloth, int f, int g, const PreRemeshLookup* lookup) {
  if (lookup && *lookup) {
    const Vec3 p = meeting_point(*cloth.x, *cloth.faces, f, g);
    Vec3 xf, nf, xg, ng;
    if ((*lookup)(f, material_point(cloth, f, p), xf, nf) && (*lookup)(g, material_point(cloth, g, p), xg, ng)) {
      double s = sign_of(ng.dot(xf - xg));
      if (s == 0) s = -sign_of(nf.dot(xg - xf));
      if (s != 0) return s;
    }
  }
  const Vec3 cf = centroid_x(*cloth.x, *cloth.faces, f), cg = centroid_x(*cloth.x, *cloth.faces, g);
  double s = sign_of(face_normal(*cloth.x, *cloth.faces, g).dot(cf - cg));
  if (s == 0) s = -sign_of(face_normal(*cloth.x, *cloth.faces, f).dot(cg - cf));
  return s != 0 ? s : 1.0;
}

}  // namespace

// Edges crossing faces (no vertex inside, none piercing): an obstacle edge through the cloth face
// pushes the cloth face out at the crossing along the edge's outward normal; a cloth edge through
// the obstacle face pushes the crossing point out along the face normal.
std::vector<SeparationConstraint> edge_crossing_constraints(const MatX3& x, const MatX3i& faces, int f,
                                                            const SeparationObstacle& ob, const MatX3& vnormals,
                                                            int o) {
  std::vector<SeparationConstraint> out;
  const std::array<int, 3> cv{faces(f, 0), faces(f, 1), faces(f, 2)}, ov{ob.faces(o, 0), ob.faces(o, 1), ob.faces(o, 2)};
  const Vec3 a = row(x, cv[0]), b = row(x, cv[1]), c = row(x, cv[2]);
  const Vec3 p = row(ob.x, ov[0]), q = row(ob.x, ov[1]), r = row(ob.x, ov[2]);
  std::array<double, 3> w;
  for (int k = 0; k < 3; ++k) {
    const int e0 = ov[k], e1 = ov[(k + 1) % 3];
    const Vec3 s0 = row(ob.x, e0), s1 = row(ob.x, e1);
    if (!collision::segment_intersects_triangle(s0, s1, a, b, c)) continue;
    const double t = plane_crossing(s0, s1, a, b, c);
    const Vec3 pt = (1 - t) * s0 + t * s1;
    Vec3 ne = row(vnormals, e0) + row(vnormals, e1);
    if (!(ne.norm() > 0)) continue;
    ne.normalize();
    project_barycentric(pt, a, b, c, w);
    for (double& wi : w) wi = std::max(wi, 0.0);
    const double sum = w[0] + w[1] + w[2];
    if (!(sum > 0)) continue;
    out.push_back(make({{cv[0], w[0] / sum}, {cv[1], w[1] / sum}, {cv[2], w[2] / sum}}, ne, ne.dot(pt)));
  }
  const Vec3 no = unit_normal(p, q, r);
  for (int k = 0; k < 3 && no.norm() > 0; ++k) {
    const int i0 = cv[k], i1 = cv[(k + 1) % 3];
    const Vec3 s0 = row(x, i0), s1 = row(x, i1);
    if (!collision::segment_intersects_triangle(s0, s1, p, q, r)) continue;
    const double t = plane_crossing(s0, s1, p, q, r);
    out.push_back(make({{i0, 1 - t}, {i1, t}}, no, no.dot(p)));
  }
  return out;
}

SeparationConstraint centroid_constraint(const MatX3i& faces, int f, const SeparationObstacle& ob, int o) {
  const Vec3 p0 = row(ob.x, ob.faces(o, 0));
  const Vec3 no = unit_normal(p0, row(ob.x, ob.faces(o, 1)), row(ob.x, ob.faces(o, 2)));
  return make({{faces(f, 0), 1.0 / 3}, {faces(f, 1), 1.0 / 3}, {faces(f, 2), 1.0 / 3}}, no, no.dot(p0));
}

std::vector<SeparationConstraint> obstacle_pair_constraints(const MatX3& x, const MatX3i& faces, int f,
                                                            const SeparationObstacle& ob, const MatX3& vnormals, int o,
                                                            double delta) {
  std::vector<SeparationConstraint> out;
  double depth;
  for (int k = 0; k < 3; ++k)  // cloth vertices behind the obstacle face: n_o · (x_i - p_o) >= δ
    if (cloth_vertex_behind(x, faces(f, k), ob, o, delta, depth)) out.push_back(cloth_vertex_constraint(faces(f, k), ob, o));
  auto pierce = obstacle_piercing_constraints(x, faces, f, ob, vnormals, o, delta);
  out.insert(out.end(), pierce.begin(), pierce.end());
  if (pierce.empty()) {
    auto edges = edge_crossing_constraints(x, faces, f, ob, vnormals, o);
    out.insert(out.end(), edges.begin(), edges.end());
  }
  // None found (a degenerate touch): the cloth face's centroid in front of the obstacle face.
  if (out.empty()) out.push_back(centroid_constraint(faces, f, ob, o));
  return out;
}

std::vector<SeparationConstraint> self_pair_constraints(const MatX3& x, const MatX3i& faces, int f, int g,
                                                        double side, double delta) {
  std::vector<SeparationConstraint> out;
  const std::array<int, 3> fv{faces(f, 0), faces(f, 1), faces(f, 2)}, gv{faces(g, 0), faces(g, 1), faces(g, 2)};
  const Vec3 m = side * face_normal(x, faces, g);  // f belongs on the positive side of m
  if (!(m.norm() > 0)) return out;
  std::array<double, 3> w;
  const Vec3 g0 = row(x, gv[0]), g1 = row(x, gv[1]), g2 = row(x, gv[2]);
  for (int i : fv) {  // f's vertices on the wrong side of g: m · (x_i - Σ w x_g) >= δ
    if (!project_barycentric(row(x, i), g0, g1, g2, w)) continue;
    if (m.dot(row(x, i) - (w[0] * g0 + w[1] * g1 + w[2] * g2)) >= delta) continue;
    out.push_back(make({{i, 1.0}, {gv[0], -w[0]}, {gv[1], -w[1]}, {gv[2], -w[2]}}, m, 0.0));
  }
  const Vec3 f0 = row(x, fv[0]), f1 = row(x, fv[1]), f2 = row(x, fv[2]);
  for (int j : gv) {  // g's vertices on the wrong side of f: m · (Σ w x_f - x_j) >= δ
    if (!project_barycentric(row(x, j), f0, f1, f2, w)) continue;
    if (m.dot(w[0] * f0 + w[1] * f1 + w[2] * f2 - row(x, j)) >= delta) continue;
    out.push_back(make({{fv[0], w[0]}, {fv[1], w[1]}, {fv[2], w[2]}, {j, -1.0}}, m, 0.0));
  }
  if (out.empty()) {  // edges crossing: centroids apart along m
    std::vector<std::pair<int, double>> t;
    for (int i : fv) t.push_back({i, 1.0 / 3});
    for (int j : gv) t.push_back({j, -1.0 / 3});
    out.push_back(make(t, m, 0.0));
  }
  return out;
}

SeparationReport separate(const SeparationCloth& cloth, const std::vector<SeparationObstacle>& obstacles,
                          const SeparationParams& params, const ConstraintSolverParams& solver,
                          const PreRemeshLookup* lookup) {
  if (!cloth.x || !cloth.u || !cloth.faces || !cloth.mass || !cloth.pinned)
    throw Error("separation: the cloth arrays are not all given");
  const int n = static_cast<int>(cloth.x->rows());
  if (cloth.u->rows() != n || cloth.mass->size() != n || static_cast<int>(cloth.pinned->size()) != n ||
      (cloth.cloth_of && static_cast<int>(cloth.cloth_of->size()) != n))
    throw Error("separation: u, mass, pinned (and cloth_of) must have one row per vertex (" + std::to_string(n) + ")");
  for (int f = 0; f < cloth.faces->rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((*cloth.faces)(f, k) < 0 || (*cloth.faces)(f, k) >= n)
        throw Error("separation: face " + std::to_string(f) + " has a vertex index out of range");
  for (std::size_t k = 0; k < obstacles.size(); ++k)
    if (obstacles[k].faces.size() > 0 &&
        (obstacles[k].faces.minCoeff() < 0 || obstacles[k].faces.maxCoeff() >= obstacles[k].x.rows()))
      throw Error("separation: obstacle " + std::to_string(k) + " has a vertex index out of range");

  MatX3& x = *cloth.x;
  const MatX3i& faces = *cloth.faces;
  const MatX3 target = x;
  SeparationReport rep;
  collision::SweptMesh cm(Eigen::MatrixXi(faces), n);
  std::vector<collision::SweptMesh> oms;
  std::vector<MatX3> onormals;
  std::vector<Eigen::MatrixXd> ox;
  for (const SeparationObstacle& o : obstacles) {
    oms.emplace_back(Eigen::MatrixXi(o.faces), static_cast<int>(o.x.rows()));
    onormals.push_back(vertex_normals(o));
    ox.push_back(dense(o.x));
  }
  auto detect = [&](std::vector<std::vector<std::array<int, 2>>>& obs, std::vector<std::array<int, 2>>& self) {
    const Eigen::MatrixXd cx = dense(x);
    obs.clear();
    int count = 0;
    const std::vector<int>* group = cloth.cloth_of;
    auto own = [&](int f) { return !group || (*group)[faces(f, 0)] == cloth.own; };
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      obs.push_back(collision::intersecting_face_pairs(cm, cx, oms[k], ox[k]));
      if (group) drop_if(obs.back(), [&](const std::array<int, 2>& p) { return !own(p[0]); });
      count += static_cast<int>(obs.back().size());
    }
    self.clear();
    if (params.self_collisions || group) self = collision::self_intersecting_face_pairs(cm, cx);
    if (group)  // pairs with a face of the own cloth; within it only with self_collisions
      drop_if(self, [&](const std::array<int, 2>& p) {
        const int a = (*group)[faces(p[0], 0)], b = (*group)[faces(p[1], 0)];
        return (a != cloth.own && b != cloth.own) || (a == b && !params.self_collisions);
      });
    return count + static_cast<int>(self.size());
  };

  std::vector<SeparationConstraint> cons;  // accumulate across rounds
  std::vector<std::vector<std::array<int, 2>>> obs_pairs;
  std::vector<std::array<int, 2>> self_pairs;
  int found = detect(obs_pairs, self_pairs);
  for (int round = 0; round < params.rounds && found > 0; ++round) {
    rep.rounds = round + 1;
    rep.pairs += found;
    const std::size_t before = cons.size();
    // Each cloth vertex behind obstacle faces leaves through the least deep of them (the nearest
    // way out); obstacle vertices piercing cloth faces push those faces out; a pair with neither
    // has edges crossing faces (edge_crossing_constraints), else its centroid leaves the face.
    std::map<int, std::array<double, 3>> exit;  // cloth vertex -> (depth, obstacle, face)
    for (std::size_t k = 0; k < obstacles.size(); ++k)
      for (const auto& [f, o] : obs_pairs[k])
        for (int j = 0; j < 3; ++j) {
          double depth;
          const int i = faces(f, j);
          if (!cloth_vertex_behind(x, i, obstacles[k], o, params.projection_thickness, depth)) continue;
          auto it = exit.find(i);
          if (it == exit.end() || depth > it->second[0]) exit[i] = {depth, double(k), double(o)};
        }
    for (const auto& [i, e] : exit)
      cons.push_back(cloth_vertex_constraint(i, obstacles[int(e[1])], int(e[2])));
    for (std::size_t k = 0; k < obstacles.size(); ++k)
      for (const auto& [f, o] : obs_pairs[k]) {
        auto c = obstacle_piercing_constraints(x, faces, f, obstacles[k], onormals[k], o, params.projection_thickness);
        bool behind = false;
        for (int j = 0; j < 3; ++j) behind |= exit.count(faces(f, j)) > 0;
        // Edge crossings are looked for even when a vertex is behind: that vertex may sit just
        // inside δ (solver tolerance) while an edge still crosses.
        if (c.empty()) c = edge_crossing_constraints(x, faces, f, obstacles[k], onormals[k], o);
        if (c.empty() && !behind) c.push_back(centroid_constraint(faces, f, obstacles[k], o));
        cons.insert(cons.end(), c.begin(), c.end());
      }
    for (const auto& [f, g] : self_pairs) {
      auto c = self_pair_constraints(x, faces, f, g, pair_side(cloth, f, g, lookup), params.projection_thickness);
      cons.insert(cons.end(), c.begin(), c.end());
    }
    rep.constraints += static_cast<int>(cons.size() - before);
    for (std::size_t j = before; j < cons.size(); ++j) {
      bool free = false;
      for (int v : cons[j].cloth) free |= v >= 0 && !(*cloth.pinned)[v];
      rep.unsolvable += !free;
    }
    SeparationProblem problem(cons, cloth, target, params.projection_thickness);
    const std::vector<int>& verts = problem.vertices();
    if (!verts.empty()) {
      Eigen::VectorXd z(3 * verts.size());
      for (std::size_t i = 0; i < verts.size(); ++i) z.segment<3>(3 * i) = row(x, verts[i]);
      ConstraintReport cr = solve_augmented_lagrangian(problem, z, solver);
      rep.worst_violation = std::max(rep.worst_violation, cr.violation);
      for (std::size_t i = 0; i < verts.size(); ++i) x.row(verts[i]) = z.segment<3>(3 * i).transpose();
    }
    found = detect(obs_pairs, self_pairs);
  }
  for (const auto& p : obs_pairs) rep.remaining_obstacle += static_cast<int>(p.size());
  rep.remaining_self = static_cast<int>(self_pairs.size());
  for (std::size_t k = 0; k < obs_pairs.size() && rep.first_remaining.empty(); ++k)
    if (!obs_pairs[k].empty())
      rep.first_remaining = ", first: cloth face " + std::to_string(obs_pairs[k][0][0]) + " and obstacle " +
                            std::to_string(k) + " face " + std::to_string(obs_pairs[k][0][1]);
  if (rep.first_remaining.empty() && !self_pairs.empty())
    rep.first_remaining = ", first: cloth faces " + std::to_string(self_pairs[0][0]) + " and " +
                          std::to_string(self_pairs[0][1]);
  rep.converged = found == 0;
  return rep;
}

}  // namespace loom::physics::response
