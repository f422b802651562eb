// The single assembly routine of all energies (METHOD.md §4).
#include "loom/physics/assembly.hpp"

#include <cmath>
#include <string>

#include "loom/core/errors.hpp"
#include "loom/physics/energies/bending.hpp"
#include "loom/physics/energies/stretching.hpp"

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
}  // namespace

void assemble(const State& s, const ExternalForces& ext, const AssemblyOptions& opt,
              SystemMatrix* matrix, AssemblyResult& out) {
  const int n = s.num_vertices();
  out = AssemblyResult{};
  out.force = Eigen::VectorXd::Zero(3 * n);
  out.hv = Eigen::VectorXd::Zero(3 * n);
  const bool want_hv = opt.elastic_hv_scale != 0.0 || opt.handle_hv_scale != 0.0;
  if (matrix) {
    if (!matrix->matches(s)) matrix->build_pattern(s);
    matrix->set_zero();
    if (opt.mass_scale != 0.0)
      for (int i = 0; i < n; ++i)
        matrix->add_diagonal_block(i, opt.mass_scale * s.mass[i], Eigen::Matrix3d::Identity());
  }
  const Material& mat = s.material;

  if (opt.terms.stretching) {
    const stretching::Stiffness k{mat.k0, mat.k1, mat.k2, mat.k3};
    for (int f = 0; f < s.num_faces(); ++f) {
      const int t[3] = {s.faces(f, 0), s.faces(f, 1), s.faces(f, 2)};
      stretching::Vec9 x;
      for (int a = 0; a < 3; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
      const Eigen::Matrix2d beta = beta_of(s, f);
      const double A = s.rest_area[f];
      const double W = stretching::energy(x, beta, A, k);
      const stretching::Vec9 g = stretching::gradient(x, beta, A, k);
      if (!std::isfinite(W) || !g.allFinite()) not_finite("stretching energy of face " + std::to_string(f));
      out.stretching_energy += W;
      for (int a = 0; a < 3; ++a) out.force.segment<3>(3 * t[a]) -= g.segment<3>(3 * a);
      if (matrix || want_hv) {
        const stretching::Mat9 H = stretching::hessian(x, beta, A, k, opt.project_psd);
        if (!H.allFinite()) not_finite("stretching Hessian of face " + std::to_string(f));
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) {
            const Eigen::Matrix3d B = H.block<3, 3>(3 * a, 3 * b);
            if (matrix) matrix->add_face_block(f, a, b, opt.elastic_scale, B);
            if (want_hv)
              out.hv.segment<3>(3 * t[a]) += opt.elastic_hv_scale * B * s.v.row(t[b]).transpose();
          }
      }
    }
  }

  if (opt.terms.bending && mat.bending > 0) {
    for (int h = 0; h < s.num_hinges(); ++h) {
      const int t[4] = {s.hinges(h, 0), s.hinges(h, 1), s.hinges(h, 2), s.hinges(h, 3)};
      bending::Vec12 x;
      for (int a = 0; a < 4; ++a) x.segment<3>(3 * a) = s.x.row(t[a]).transpose();
      const double rest = s.hinge_rest_angle[h], w = s.hinge_weight[h];
      const double W = bending::energy(x, rest, w, mat.bending);
      const bending::Vec12 g = bending::gradient(x, rest, w, mat.bending);
      if (!std::isfinite(W) || !g.allFinite()) not_finite("bending energy of hinge " + std::to_string(h));
      out.bending_energy += W;
      for (int a = 0; a < 4; ++a) out.force.segment<3>(3 * t[a]) -= g.segment<3>(3 * a);
      if (matrix || want_hv) {
        const bending::Mat12 H = bending::hessian(x, rest, w, mat.bending);  // PSD by construction
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) {
            const Eigen::Matrix3d B = H.block<3, 3>(3 * a, 3 * b);
            if (matrix) matrix->add_hinge_block(h, a, b, opt.elastic_scale, B);
            if (want_hv)
              out.hv.segment<3>(3 * t[a]) += opt.elastic_hv_scale * B * s.v.row(t[b]).transpose();
          }
      }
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
    const double k = ext.handle_stiffness;
    for (std::size_t j = 0; j < ext.handle_vertices.size(); ++j) {
      const int i = ext.handle_vertices[j];
      const Eigen::Vector3d xi = s.x.row(i).transpose(), target = ext.handle_targets.row(j).transpose();
      out.handle_energy += handle_spring::energy(xi, target, k);
      out.force.segment<3>(3 * i) -= handle_spring::gradient(xi, target, k);
      if (matrix) matrix->add_diagonal_block(i, opt.handle_scale * k, Eigen::Matrix3d::Identity());
      if (want_hv) out.hv.segment<3>(3 * i) += opt.handle_hv_scale * k * s.v.row(i).transpose();
    }
  }
}

}  // namespace loom::physics
