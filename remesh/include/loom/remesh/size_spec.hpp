#pragma once
// Analytic sizing fields for static remeshing (`loom remesh --size SPEC`, `loom quality`).
// A field maps a material point u (m) to a sizing tensor (m^-2). CGAL-free.
#include <functional>
#include <string>

#include "loom/remesh/sizing_tensors.hpp"

namespace loom::remesh {

using MetricField = std::function<Tensor2(const Eigen::Vector2d& u)>;

// Uniform isotropic size h (m): M = I/h².
MetricField uniform_metric(double h);
// Uniform anisotropic: principal sizes hx along the direction at `degrees` from u_x, hy across.
MetricField anisotropic_metric(double hx, double hy, double degrees);
// Isotropic, size varying linearly from h0 at u_x = x0 to h1 at u_x = x1 (held beyond).
MetricField graded_metric(double h0, double h1, double x0 = 0.0, double x1 = 1.0);

// SPEC grammar:  "h"  |  "hx,hy,deg"  |  "graded:h0,h1"  |  "graded:h0,h1,x0,x1".
// Sizes must be positive and finite. Throws loom::Error naming the bad part of the spec.
MetricField parse_size_spec(const std::string& spec);

}  // namespace loom::remesh
