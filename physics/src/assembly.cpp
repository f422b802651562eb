// The single assembly routine of all energies (METHOD.md §4).
#include "loom/physics/assembly.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>
#include <vector>

#include "loom/core/errors.hpp"
#include "loom/core/parallel.hpp"
#include "loom/physics/energies/bending.hpp"
#include "loom/physics/energies/data_stretching.hpp"
#include "loom/physics/energies/stretching.hpp"
#include "loom/physics/materials/data_material.hpp"
#include "loom/physics/vertex_corners.hpp"

namespace loom::physics {

namespace {
[[noreturn]] void not_finite(const std::string& what) {
  throw SolverError(what + " is not finite (NaN or overflow)");
}

Eigen::Matrix2d beta_of(const State& s, int f) {
  Eigen::Matrix2d b;
  b << s.Dm_inv(f, 0), s.Dm_inv(f, 1), s.Dm_inv(f, 2), s.Dm_inv(f, 3);
  return b;
}
// Elements (faces, hinges) whose local terms are computed in parallel before being summed
// serially: bounds the per-element storage (a 12 x 12 Hessian is 1.1 KB) at any mesh size.
constexpr int kAssemblyBatch = 16384;

// One batch's local terms, one slot per element: energy, gradient and (when wanted) Hessian.
template <class Vec, class Mat>
struct ElementBatch {
  std::vector<double> energy;
  std::vector<Vec> gradient;
  std::vector<Mat> hessian;
  void resize(int count, bool with_hessian) {
    energy.resize(count), gradient.resize(count);
    hessian.resize(with_hessian ? count : 0);
  }
};

// Adds the terms of a batch of elements (first .. first + count - 1, rows of K vertices) to the
// force, the matrix and H v, in parallel over vertices: vertex w takes the corners at it in
// element order (VertexCorners), from cursor[w] on. A vertex owns its force and H v rows and the
// matrix's column block 3w..3w+2, to which block (t[a], w) of every element belongs, so every
// entry receives the same additions in the same order as in one serial loop over the elements:
// the sums are bit-identical to that loop's for any thread count.
template <int K, class Vec, class Mat, class AddBlock>
void add_batch_terms(const VertexCorners& corners, const int* elements, int first, int count,
                     const std::vector<Vec>& gradient, const std::vector<Mat>& hessian, bool want_H,
                     bool want_hv, double hv_scale, const AddBlock& add_block, const State& s,
                     AssemblyResult& out, std::vector<int>& cursor) {
  const int last = first + count;
  core::parallel_for(cursor.size(), [&](std::size_t vertex) {
    const int w = static_cast<int>(vertex);
    int& i = cursor[vertex];
    while (i < corners.end(w) && corners.element(i) < last) {
      // the corners of element e at w: one, or several when e repeats the vertex (a seam)
      const int e = corners.element(i);
      int run_end = i + 1;
      while (run_end < corners.end(w) && corners.element(run_end) == e) ++run_end;
      const std::size_t j = static_cast<std::size_t>(e - first);
      for (int k = i; k < run_end; ++k)
        out.force.segment<3>(3 * w) -= gradient[j].template segment<3>(3 * corners.corner(k));
      if (want_H) {
        const Mat& H = hessian[j];
        // blocks (t[a], w) in the serial loop's order: a outer, the corners at w inner
        for (int a = 0; a < K; ++a)
          for (int k = i; k < run_end; ++k) {
            const int c = corners.corner(k);
            add_block(e, a, c, H.template block<3, 3>(3 * a, 3 * c));
          }
        if (want_hv)
          for (int k = i; k < run_end; ++k) {
            const int c = corners.corner(k);
            for (int b = 0; b < K; ++b) {
              const Eigen::Matrix3d B = H.template block<3, 3>(3 * c, 3 * b);
              out.hv.segment<3>(3 * w) += hv_scale * B * s.v.row(elements[K * e + b]).transpose();
            }
          }
      }
      i = run_end;
    }
  });
}

// The first corner of every vertex: where add_batch_terms starts.
std::vector<int> first_corners(const VertexCorners& corners) {
  std::vector<int> cursor(static_cast<std::size_t>(corners.vertices()));
  for (int v = 0; v < corners.vertices(); ++v) cursor[static_cast<std::size_t>(v)] = corners.begin(v);
  return cursor;
}

// Slot of the entry (3i, 3j + c) in the compressed column-major matrix, or -1 when the block
// (vertex i, vertex j) is not in the fixed sparsity pattern; rows 3i..3i+2 follow contiguously.
int block_slot(const Eigen::SparseMatrix<double>& A, int i, int j, int c) {
  const int col = 3 * j + c;
  const int* inner = A.innerIndexPtr();
  const int begin = A.outerIndexPtr()[col];
  const int end = A.isCompressed() ? A.outerIndexPtr()[col + 1] : begin + A.innerNonZeroPtr()[col];
  const int* it = std::lower_bound(inner + begin, inner + end, 3 * i);
  return (it != inner + end && *it == 3 * i) ? static_cast<int>(it - inner) : -1;
}

// The value slots of a pair's blocks (a, b) between two of its cloth vertices: entry
// (3 v[a], 3 v[b] + c) for c = 0..2, or -1 when the block is not in the fixed pattern (or is
// not between two distinct cloth vertices). Looked up for all pairs in parallel before the
// pairs' terms are added in order.
using PairSlots = std::array<std::array<int, 3>, 16>;
PairSlots pair_slots(const Eigen::SparseMatrix<double>& A, const std::array<int, 4>& v, int n) {
  PairSlots out;
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) {
      std::array<int, 3>& slot = out[4 * a + b];
      slot.fill(-1);
      if (v[a] < 0 || v[b] < 0 || v[a] >= n || v[b] >= n || v[a] == v[b]) continue;  // out of range: refused later
      if (block_slot(A, v[a], v[b], 0) < 0) continue;
      for (int c = 0; c < 3; ++c) {
        slot[c] = block_slot(A, v[a], v[b], c);
        assert(slot[c] >= 0 && A.innerIndexPtr()[slot[c] + 2] == 3 * v[a] + 2);
      }
    }
  return out;
}

// Adds scale * c (w ⊗ P)(w ⊗ P)ᵀ over a pair's cloth participants, P = nnᵀ (repulsion) or
// T = I - nnᵀ (friction), both symmetric PSD. A block (a, b) between two cloth vertices that is
// not in the fixed pattern (self pairs join distant vertices) is dropped and replaced by
// |c w_a w_b| P on both diagonal blocks a and b: the difference, |β| [[1, -sgn β], [-sgn β, 1]] ⊗ P,
// is PSD, so the result stays symmetric PSD (a diagonal-dominance correction of the dropped
// coupling) and the pattern never changes.
void add_pair_blocks(SystemMatrix& M, const PairSlots& slots, const std::array<int, 4>& v, const std::array<double, 4>& w,
                     double c, const Eigen::Matrix3d& P, double scale) {
  double* value = M.matrix().valuePtr();
  for (int a = 0; a < 4; ++a) {
    if (v[a] < 0) continue;
    for (int b = 0; b < 4; ++b) {
      if (v[b] < 0) continue;
      const double beta = c * w[a] * w[b];
      const std::array<int, 3>& slot = slots[4 * a + b];
      if (v[a] == v[b]) {
        M.add_diagonal_block(v[a], scale * beta, P);
      } else if (slot[0] >= 0) {
        const double s = scale * beta;
        for (int col = 0; col < 3; ++col)
          for (int r = 0; r < 3; ++r) value[slot[col] + r] += s * P(r, col);
      } else {
        M.add_diagonal_block(v[a], scale * std::abs(beta), P);
      }
    }
  }
}

// Σ_k w_k v_k over a pair's cloth participants plus the obstacle part.
Eigen::Vector3d pair_velocity(const response::RepulsionPair& p, const State& s) {
  Eigen::Vector3d u = p.fixed_velocity;
  for (int k = 0; k < 4; ++k)
    if (p.cloth[k] >= 0) u += p.w[k] * s.v.row(p.cloth[k]).transpose();
  return u;
}
}  // namespace

Eigen::VectorXd hinge_bending_stiffness(const State& s) {
  const int h = s.num_hinges();
  const DataMaterial* data = data_material_of(s.material);
  if (!data) return Eigen::VectorXd::Constant(h, s.material.bending);
  Eigen::VectorXd k(h);
  auto material_area = [&](int a, int b, int c) {
    const Eigen::Vector2d p = s.u.row(b) - s.u.row(a), q = s.u.row(c) - s.u.row(a);
    return 0.5 * std::abs(p.x() * q.y() - p.y() * q.x());
  };
  core::parallel_for(static_cast<std::size_t>(h), [&](std::size_t j) {  // one slot per hinge
    const int i = static_cast<int>(j);
    const int t[4] = {s.hinges(i, 0), s.hinges(i, 1), s.hinges(i, 2), s.hinges(i, 3)};
    bending::Vec12 x;
    for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
    // ARCSIM_FORMAT.md §7.4: ARCSim's θ has the opposite sign of Loom's dihedral_angle
    const double theta = -bending::dihedral_angle(x);
    Eigen::Vector2d du;
    double a1, a2;
    if (s.face_u.rows() > 0) {  // seams: each face's own corners (physics/state.hpp)
      const int f1 = s.hinge_faces(i, 0), f2 = s.hinge_faces(i, 1);
      du = Eigen::Vector2d::Zero();
      for (int c = 0; c < 3; ++c)  // (build_state checked that the hinge is an edge of f1)
        if (s.faces(f1, c) == t[0]) du = corner_u(s, f1, (c + 1) % 3) - corner_u(s, f1, c);
      a1 = s.rest_area[f1], a2 = s.rest_area[f2];
    } else {
      du = (s.u.row(t[1]) - s.u.row(t[0])).transpose();  // vert n0 -> n1, both sides
      a1 = material_area(t[0], t[1], t[2]), a2 = material_area(t[1], t[0], t[3]);
    }
    const double kappa = hinge_curvature(theta, du.norm(), a1, a2);
    if (!std::isfinite(kappa)) not_finite("curvature of hinge " + std::to_string(i));
    k[i] = data->bending_edge_stiffness(kappa, du, du);
  });
  return k;
}

void assemble(const State& s, const ExternalForces& ext, const AssemblyOptions& opt,
              SystemMatrix* matrix, AssemblyResult& out) {
  const int n = s.num_vertices();
  out = AssemblyResult{};
  out.force = Eigen::VectorXd::Zero(3 * n);
  out.hv = Eigen::VectorXd::Zero(3 * n);
  const bool want_hv =
      opt.elastic_hv_scale != 0.0 || opt.handle_hv_scale != 0.0 || opt.repulsion_hv_scale != 0.0;
  if (matrix) {
    if (!matrix->matches(s)) matrix->build_pattern(s);
    matrix->set_zero();
    if (opt.mass_scale != 0.0)
      for (int i = 0; i < n; ++i)
        matrix->add_diagonal_block(i, opt.mass_scale * s.mass[i], Eigen::Matrix3d::Identity());
  }
  const Material& mat = s.material;

  const DataMaterial* data = data_material_of(mat);
  if (opt.terms.stretching) {
    const stretching::Stiffness k{mat.k0, mat.k1, mat.k2, mat.k3};
    const bool exact_data = data && mat.stiffness_derivative;
    const bool want_H = matrix || want_hv;
    ElementBatch<stretching::Vec9, stretching::Mat9> batch;
    VertexCorners local;
    const VertexCorners& corners = matrix ? matrix->face_corners() : (local = VertexCorners(s.faces, n));
    std::vector<int> cursor = first_corners(corners);
    const auto add_face_block = [&](int f, int a, int b, const Eigen::Matrix3d& B) {
      if (matrix) matrix->add_face_block(f, a, b, opt.elastic_scale, B);
    };
    for (int first = 0; first < s.num_faces(); first += kAssemblyBatch) {
      const int count = std::min(kAssemblyBatch, s.num_faces() - first);
      // The face terms in parallel, one slot per face (METHOD.md §4)...
      batch.resize(count, want_H);
      core::parallel_for(static_cast<std::size_t>(count), [&](std::size_t j) {
        const int f = first + static_cast<int>(j);
        const int t[3] = {s.faces(f, 0), s.faces(f, 1), s.faces(f, 2)};
        stretching::Vec9 x;
        for (int a = 0; a < 3; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
        const Eigen::Matrix2d beta = beta_of(s, f);
        const double A = s.rest_area[f];
        // data-driven: K(G) per face (ARCSIM_FORMAT.md §8.3), exact or with K frozen
        if (data && !data_stretching::green_strain(x, beta).allFinite())
          not_finite("Green strain of face " + std::to_string(f));
        const double W = data ? data_stretching::energy(x, beta, A, *data) : stretching::energy(x, beta, A, k);
        const stretching::Vec9 g = !data      ? stretching::gradient(x, beta, A, k)
                                   : exact_data ? data_stretching::gradient(x, beta, A, *data)
                                                : data_stretching::frozen_gradient(x, beta, A, *data);
        if (!std::isfinite(W) || !g.allFinite()) not_finite("stretching energy of face " + std::to_string(f));
        batch.energy[j] = W, batch.gradient[j] = g;
        if (want_H) {
          stretching::Mat9& H = batch.hessian[j];
          H = !data      ? stretching::hessian(x, beta, A, k, opt.project_psd)
              : exact_data ? data_stretching::hessian(x, beta, A, *data, opt.project_psd)
                           : data_stretching::frozen_hessian(x, beta, A, *data, opt.project_psd);
          if (!H.allFinite()) not_finite("stretching Hessian of face " + std::to_string(f));
        }
      });
      // ...then added per vertex in face order (the same sums as one serial loop over faces).
      for (int j = 0; j < count; ++j) out.stretching_energy += batch.energy[j];
      add_batch_terms<3>(corners, s.faces.data(), first, count, batch.gradient, batch.hessian, want_H, want_hv,
                         opt.elastic_hv_scale, add_face_block, s, out, cursor);
    }
  }

  if (opt.terms.bending && (data || mat.bending > 0)) {
    // k_b per hinge: constant, or the data material's k_e at these positions (ARCSIM_FORMAT.md
    // §8.4-§8.5: the same energy form with k_b = k_e, frozen while differentiating)
    const Eigen::VectorXd kb = hinge_bending_stiffness(s);
    const bool want_H = matrix || want_hv;
    ElementBatch<bending::Vec12, bending::Mat12> batch;
    VertexCorners local;
    const VertexCorners& corners = matrix ? matrix->hinge_corners() : (local = VertexCorners(s.hinges, n));
    std::vector<int> cursor = first_corners(corners);
    const auto add_hinge_block = [&](int h, int a, int b, const Eigen::Matrix3d& B) {
      if (matrix) matrix->add_hinge_block(h, a, b, opt.elastic_scale, B);
    };
    for (int first = 0; first < s.num_hinges(); first += kAssemblyBatch) {
      const int count = std::min(kAssemblyBatch, s.num_hinges() - first);
      batch.resize(count, want_H);
      core::parallel_for(static_cast<std::size_t>(count), [&](std::size_t j) {
        const int h = first + static_cast<int>(j);
        const int t[4] = {s.hinges(h, 0), s.hinges(h, 1), s.hinges(h, 2), s.hinges(h, 3)};
        bending::Vec12 x;
        for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
        const double rest = s.hinge_rest_angle[h], w = s.hinge_weight[h];
        const double W = bending::energy(x, rest, w, kb[h]);
        const bending::Vec12 g = bending::gradient(x, rest, w, kb[h]);
        if (!std::isfinite(W) || !g.allFinite()) not_finite("bending energy of hinge " + std::to_string(h));
        batch.energy[j] = W, batch.gradient[j] = g;
        if (want_H) batch.hessian[j] = bending::hessian(x, rest, w, kb[h]);  // PSD by construction
      });
      for (int j = 0; j < count; ++j) out.bending_energy += batch.energy[j];
      add_batch_terms<4>(corners, s.hinges.data(), first, count, batch.gradient, batch.hessian, want_H, want_hv,
                         opt.elastic_hv_scale, add_hinge_block, s, out, cursor);
    }
  }

  if (opt.terms.gravity) {
    for (int i = 0; i < n; ++i) {
      out.force.segment<3>(3 * i) += s.mass[i] * ext.gravity;
      out.gravity_energy -= s.mass[i] * ext.gravity.dot(s.x.row(i).transpose());
    }
  }

  if (opt.terms.wind && (ext.wind.density > 0 || ext.wind.drag > 0)) {
    for (int f = 0; f < s.num_faces(); ++f) {
      const int t[3] = {s.faces(f, 0), s.faces(f, 1), s.faces(f, 2)};
      const Eigen::Vector3d vf = (s.v.row(t[0]) + s.v.row(t[1]) + s.v.row(t[2])).transpose() / 3.0;
      const Eigen::Vector3d F = wind::face_force(s.x.row(t[0]).transpose(), s.x.row(t[1]).transpose(),
                                                 s.x.row(t[2]).transpose(), s.rest_area[f], vf, ext.wind);
      if (!F.allFinite()) not_finite("wind force on face " + std::to_string(f));
      for (int a = 0; a < 3; ++a) out.force.segment<3>(3 * t[a]) += F / 3.0;
    }
  }

  if (opt.terms.handles && ext.handle_stiffness > 0) {
    for (std::size_t j = 0; j < ext.handle_vertices.size(); ++j) {
      const int i = ext.handle_vertices[j];
      const double k = ext.handle_stiffness * (ext.handle_weights.empty() ? 1.0 : ext.handle_weights[j]);
      const Eigen::Vector3d xi = s.x.row(i).transpose(), target = ext.handle_targets.row(j).transpose();
      out.handle_energy += handle_spring::energy(xi, target, k);
      out.force.segment<3>(3 * i) -= handle_spring::gradient(xi, target, k);
      if (matrix) matrix->add_diagonal_block(i, opt.handle_scale * k, Eigen::Matrix3d::Identity());
      if (want_hv) out.hv.segment<3>(3 * i) += opt.handle_hv_scale * k * s.v.row(i).transpose();
    }
  }

  const bool pairs_on = !ext.repulsion_pairs.empty() && ext.repulsion_stiffness > 0 && ext.repulsion_thickness > 0;
  if (pairs_on && (opt.terms.repulsion || opt.terms.friction)) {
    const double k = ext.repulsion_stiffness, d = ext.penalty_range();
    // The contact terms' linearisation point: the inertial predictor x + dt v, or x.
    const bool predictor = opt.contact_predictor_dt != 0.0;
    MatX3 predicted;
    if (predictor) predicted = s.x + opt.contact_predictor_dt * s.v;
    const MatX3& xc = predictor ? predicted : s.x;
    // In parallel: each pair's violation at xc and, for the active ones, their block slots;
    // then the terms are added pair by pair in order.
    const std::size_t pairs = ext.repulsion_pairs.size();
    std::vector<double> violation(pairs, 0.0);
    std::vector<PairSlots> slots(matrix ? pairs : 0);
    core::parallel_for(pairs, [&](std::size_t j) {
      const response::RepulsionPair& p = ext.repulsion_pairs[j];
      for (int a = 0; a < 4; ++a)
        if (p.cloth[a] >= n) return;  // refused below
      double sep = p.fixed;
      for (int a = 0; a < 4; ++a)
        if (p.cloth[a] >= 0) sep += p.w[a] * p.n.dot(xc.row(p.cloth[a]).transpose());
      violation[j] = std::max(d - sep, 0.0);
      if (matrix && violation[j] > 0.0) slots[j] = pair_slots(matrix->matrix(), p.cloth, n);
    });
    for (std::size_t j = 0; j < pairs; ++j) {
      const response::RepulsionPair& p = ext.repulsion_pairs[j];
      for (int a = 0; a < 4; ++a)
        if (p.cloth[a] >= n) throw SolverError("repulsion pair " + std::to_string(j) + " names vertex " +
                                               std::to_string(p.cloth[a]) + " of " + std::to_string(n));
      const double viol = violation[j];
      if (viol <= 0.0) continue;
      ++out.active_repulsion_pairs;
      if (opt.terms.repulsion) {
        // METHOD.md §5, penalty k v³/(6d) with Hessian (k v/d)(w ⊗ n)(w ⊗ n)ᵀ
        const double W = response::repulsion_energy(p, xc, k, d, &out.force, nullptr);
        if (!std::isfinite(W)) not_finite("repulsion energy of pair " + std::to_string(j));
        out.repulsion_energy += W;
        const double c = k * viol / d;
        const Eigen::Matrix3d N = p.n * p.n.transpose();
        if (matrix) add_pair_blocks(*matrix, slots[j], p.cloth, p.w, c, N, opt.repulsion_scale);
        if (want_hv && opt.repulsion_hv_scale != 0.0 && !predictor) {
          // the exact product H v over the cloth participants (not the pattern-treated matrix).
          // The obstacle's part of the separation is already its end-of-step value (`fixed`),
          // so only the cloth's motion is linearised; a common translation of a self pair feels
          // nothing (its weights sum to zero)
          const Eigen::Vector3d Hu = c * p.n * p.n.dot(pair_velocity(p, s) - p.fixed_velocity);
          for (int a = 0; a < 4; ++a)
            if (p.cloth[a] >= 0) out.hv.segment<3>(3 * p.cloth[a]) += opt.repulsion_hv_scale * p.w[a] * Hu;
        }
      }
      if (opt.terms.friction && opt.friction_dt > 0) {
        // METHOD.md §5, implicit Coulomb friction: force -C v, C = c (w ⊗ T)(w ⊗ T)ᵀ
        const double c = response::friction_coefficient(p, xc, s, k, d, opt.friction_dt, ext.friction_min_slip_speed);
        if (!std::isfinite(c)) not_finite("friction coefficient of pair " + std::to_string(j));
        if (c <= 0) continue;
        const Eigen::Matrix3d T = Eigen::Matrix3d::Identity() - p.n * p.n.transpose();
        const Eigen::Vector3d ft = -c * (T * pair_velocity(p, s));
        for (int a = 0; a < 4; ++a)
          if (p.cloth[a] >= 0) out.force.segment<3>(3 * p.cloth[a]) += p.w[a] * ft;
        if (matrix && opt.friction_scale != 0.0) add_pair_blocks(*matrix, slots[j], p.cloth, p.w, c, T, opt.friction_scale);
      }
    }
  }
}

}  // namespace loom::physics
