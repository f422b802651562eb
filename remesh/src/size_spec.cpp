// Analytic sizing fields and their command-line spec. CGAL-free.
#include "loom/remesh/size_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "loom/core/errors.hpp"
#include "loom/core/format.hpp"

namespace loom::remesh {

namespace {

void require_size(double h, const std::string& what) {
  if (!(h > 0) || !std::isfinite(h)) throw Error("size spec: " + what + " must be a positive size in m (got " + num(h) + ")");
}

std::vector<double> parse_numbers(const std::string& text, const std::string& spec) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    std::size_t comma = text.find(',', start);
    std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    double d = std::strtod(part.c_str(), &end);
    if (part.empty() || end == part.c_str() || *end)
      throw Error("size spec '" + spec + "': '" + part + "' is not a number (expected h, hx,hy,deg or graded:h0,h1[,x0,x1])");
    out.push_back(d);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

MetricField uniform_metric(double h) {
  require_size(h, "h");
  Tensor2 M = Tensor2::Identity() / (h * h);
  return [M](const Eigen::Vector2d&) { return M; };
}

MetricField anisotropic_metric(double hx, double hy, double degrees) {
  require_size(hx, "hx");
  require_size(hy, "hy");
  if (!std::isfinite(degrees)) throw Error("size spec: angle must be finite");
  const double a = degrees * M_PI / 180.0;
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  Tensor2 M = R * Eigen::Vector2d(1 / (hx * hx), 1 / (hy * hy)).asDiagonal() * R.transpose();
  return [M](const Eigen::Vector2d&) { return M; };
}

MetricField graded_metric(double h0, double h1, double x0, double x1) {
  require_size(h0, "h0");
  require_size(h1, "h1");
  if (!(x1 > x0)) throw Error("size spec: graded range needs x0 < x1 (got " + num(x0) + ", " + num(x1) + ")");
  return [=](const Eigen::Vector2d& u) {
    double t = std::clamp((u.x() - x0) / (x1 - x0), 0.0, 1.0);
    double h = h0 + (h1 - h0) * t;
    return Tensor2(Tensor2::Identity() / (h * h));
  };
}

MetricField parse_size_spec(const std::string& spec) {
  const std::string graded = "graded:";
  if (spec.compare(0, graded.size(), graded) == 0) {
    auto v = parse_numbers(spec.substr(graded.size()), spec);
    if (v.size() == 2) return graded_metric(v[0], v[1]);
    if (v.size() == 4) return graded_metric(v[0], v[1], v[2], v[3]);
    throw Error("size spec '" + spec + "': graded takes h0,h1 or h0,h1,x0,x1");
  }
  auto v = parse_numbers(spec, spec);
  if (v.size() == 1) return uniform_metric(v[0]);
  if (v.size() == 3) return anisotropic_metric(v[0], v[1], v[2]);
  throw Error("size spec '" + spec + "': expected 1 value (h) or 3 values (hx,hy,deg), got " + std::to_string(v.size()));
}

}  // namespace loom::remesh
