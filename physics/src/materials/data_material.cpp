// The data-driven cloth material (ARCSIM_FORMAT.md §8.1-§8.4, §8.9, §2.3).
#include "loom/physics/materials/data_material.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "loom/core/errors.hpp"

namespace loom::physics {

using namespace data_material;

namespace {
constexpr double kPi = 3.14159265358979323846;

[[noreturn]] void bad(const std::string& file, const std::string& key, const std::string& what) {
  throw ParseError(file, 0, key + ": " + what);
}

std::string index_path(const char* key, std::size_t r) { return std::string(key) + "[" + std::to_string(r) + "]"; }
std::string index_path(const char* key, std::size_t r, std::size_t c) {
  return index_path(key, r) + "[" + std::to_string(c) + "]";
}

// A finite number at j (a JSON integer or real; the reference's real fields also take booleans,
// §1.2, which no material file uses: Loom rejects them).
double finite_number(const core::json& j, const std::string& file, const std::string& key) {
  if (!j.is_number()) bad(file, key, "expected a number, got " + core::json_type_name(j));
  const double d = j.get<double>();
  if (!std::isfinite(d)) bad(file, key, "value is not finite");
  return d;
}

// Reads the first R x C numbers of an array of arrays (§8.1: extra rows and columns are ignored).
template <std::size_t R, std::size_t C>
void read_table(const core::json& j, const char* key, const std::string& file,
                std::array<std::array<double, C>, R>& out) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) bad(file, key, "missing (a " + std::to_string(R) + " x " + std::to_string(C) + " table)");
  if (!it->is_array()) bad(file, key, "expected an array of " + std::to_string(R) + " rows, got " + core::json_type_name(*it));
  if (it->size() < R)
    bad(file, key, "has " + std::to_string(it->size()) + " rows, needs " + std::to_string(R) + " of " +
                       std::to_string(C) + " numbers");
  for (std::size_t r = 0; r < R; ++r) {
    const core::json& row = (*it)[r];
    if (!row.is_array()) bad(file, index_path(key, r), "expected an array of " + std::to_string(C) + " numbers, got " + core::json_type_name(row));
    if (row.size() < C)
      bad(file, index_path(key, r), "has " + std::to_string(row.size()) + " numbers, needs " + std::to_string(C));
    for (std::size_t c = 0; c < C; ++c) out[r][c] = finite_number(row[c], file, index_path(key, r, c));
  }
}

// Weights (1 - t, t) of a linear blend.
inline double lerp_weight(int corner, double t) { return corner ? t : 1.0 - t; }
}  // namespace

MaterialTable parse_material_table(const core::json& j, const std::string& file) {
  if (!j.is_object()) bad(file, "(top level)", "expected an object with density, stretching and bending, got " + core::json_type_name(j));
  MaterialTable t;
  const auto d = j.find("density");
  if (d == j.end() || d->is_null()) bad(file, "density", "missing (area density, kg/m^2)");
  t.density = finite_number(*d, file, "density");
  if (!(t.density > 0)) bad(file, "density", "must be positive (kg/m^2), got " + d->dump());
  read_table(j, "stretching", file, t.stretching);
  read_table(j, "bending", file, t.bending);
  return t;
}

MaterialTable read_material_table(const std::string& path) {
  core::json j;
  try {
    j = core::read_json_file(path, /*allow_comments=*/true);
  } catch (const core::json::exception& e) {
    // read_json_file turns syntax errors into ParseError; a number that overflows a double
    // (e.g. 1e999) surfaces as the JSON library's own out_of_range error
    throw ParseError(path, 0, e.what());
  }
  return parse_material_table(j, path);
}

Eigen::Vector4d stretching_sample_value(const MaterialTable& table, double G00, double G11, double G01) {
  // §8.2 step 1: C = 2G + I
  const double C00 = 2 * G00 + 1, C11 = 2 * G11 + 1, C01 = 2 * G01;
  // step 2: the largest eigenvalue
  const double lambda1 = 0.5 * (C00 + C11) + std::sqrt(C01 * C01 + 0.25 * (C00 - C11) * (C00 - C11));
  // step 3: its eigenvector (only its direction matters, so it is not normalised: atan2 is
  // scale-invariant)
  Eigen::Vector2d e1;
  if (C01 != 0.0) e1 = Eigen::Vector2d(lambda1 - C11, C01);
  else e1 = C00 >= C11 ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
  // step 4: the largest principal stretch
  const double s1 = std::sqrt(lambda1);
  // step 5: direction coordinate (double atan2; the reference uses atan2f)
  const double phi = std::abs(std::atan2(e1[1], e1[0]));
  // a = 8φ/π in [0, 4]: rows S1..S5 are 4 intervals of 22.5°; the clamp keeps ia <= 3
  constexpr double kDirectionIntervals = kStretchRows - 2;
  const double a = std::clamp(kDirectionIntervals * phi / (0.5 * kPi), 0.0, kDirectionIntervals - kDirectionClampEps);
  const int ia = static_cast<int>(std::floor(a));
  const double alpha = a - ia;
  // step 6: strain-level coordinate
  const double sigma = std::clamp(kStretchLevelScale * (s1 - 1.0), 0.0, 1.0 - kStretchLevelClampEps);
  // step 7: c = (1 - σ) S0 + σ [(1 - α) S_{1+ia} + α S_{2+ia}]
  Eigen::Vector4d c;
  for (int m = 0; m < kStretchCols; ++m)
    c[m] = (1.0 - sigma) * table.stretching[0][m] +
           sigma * ((1.0 - alpha) * table.stretching[1 + ia][m] + alpha * table.stretching[2 + ia][m]);
  // step 8: K = 2 max(c, 0)
  return 2.0 * c.cwiseMax(0.0);
}

DataMaterial::DataMaterial(const MaterialTable& table, const MaterialMultipliers& mult, std::string source)
    : source_(std::move(source)), table_(table), mult_(mult) {
  // §8.9: effective factors
  density_ = table.density * mult.density_mult * mult.thicken;
  const double stretch_factor = mult.stretching_mult * mult.thicken;
  const double bend_factor = mult.bending_mult * mult.thicken;
  samples_.resize(static_cast<std::size_t>(kGrid) * kGrid * kGrid);
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int k = 0; k < kGrid; ++k)
        samples_[static_cast<std::size_t>((i * kGrid + j) * kGrid + k)] =
            stretch_factor * stretching_sample_value(table, kStrainOrigin + i * kGridStep,
                                                     kStrainOrigin + j * kGridStep, k * kGridStep);
  for (int r = 0; r < kBendRows; ++r)
    for (int c = 0; c < kBendCols; ++c) bending_[r][c] = bend_factor * table.bending[r][c];
}

StretchStiffness DataMaterial::stretching_stiffness(double G00, double G11, double G01) const {
  if (!std::isfinite(G00) || !std::isfinite(G11) || !std::isfinite(G01))
    throw SolverError("stretching stiffness: the Green strain is not finite");
  // §8.3: grid coordinates, clamped to [0, 29 - 1e-5]; the cell (floor) is then at most 28
  const double hi = (kGrid - 1) - kLookupClampEps;
  const double raw[3] = {(G00 - kStrainOrigin) * kGrid, (G11 - kStrainOrigin) * kGrid, std::abs(G01) * kGrid};
  // d(coordinate)/dG: 30 inside the box, 0 where clamped; r = 30 |G01| has slope 30 sgn(G01)
  const double slope[3] = {static_cast<double>(kGrid), static_cast<double>(kGrid),
                           G01 < 0 ? -static_cast<double>(kGrid) : static_cast<double>(kGrid)};
  int cell[3];
  double frac[3], dcoord[3];
  for (int a = 0; a < 3; ++a) {
    const bool clamped = !(raw[a] >= 0.0 && raw[a] <= hi);
    const double x = std::clamp(raw[a], 0.0, hi);
    cell[a] = std::min(static_cast<int>(std::floor(x)), kGrid - 2);
    frac[a] = x - cell[a];
    dcoord[a] = clamped ? 0.0 : slope[a];
  }
  StretchStiffness out;
  // Trilinear blend of the 8 corners and its derivatives in the fractions: ∂/∂frac_a replaces the
  // weight of axis a by ±1; the mixed ∂²/∂frac_a∂frac_b does so on both axes.
  for (int c0 = 0; c0 < 2; ++c0)
    for (int c1 = 0; c1 < 2; ++c1)
      for (int c2 = 0; c2 < 2; ++c2) {
        const Eigen::Vector4d& s = sample(cell[0] + c0, cell[1] + c1, cell[2] + c2);
        const double w[3] = {lerp_weight(c0, frac[0]), lerp_weight(c1, frac[1]), lerp_weight(c2, frac[2])};
        const double dw[3] = {c0 ? 1.0 : -1.0, c1 ? 1.0 : -1.0, c2 ? 1.0 : -1.0};
        out.K += w[0] * w[1] * w[2] * s;
        out.dK.col(0) += dw[0] * w[1] * w[2] * dcoord[0] * s;
        out.dK.col(1) += w[0] * dw[1] * w[2] * dcoord[1] * s;
        out.dK.col(2) += w[0] * w[1] * dw[2] * dcoord[2] * s;
        out.d2K.col(0) += dw[0] * dw[1] * w[2] * dcoord[0] * dcoord[1] * s;
        out.d2K.col(1) += dw[0] * w[1] * dw[2] * dcoord[0] * dcoord[2] * s;
        out.d2K.col(2) += w[0] * dw[1] * dw[2] * dcoord[1] * dcoord[2] * s;
      }
  return out;
}

double DataMaterial::bending_side_stiffness(double kappa, const Eigen::Vector2d& du) const {
  if (!std::isfinite(kappa)) throw SolverError("bending stiffness: the hinge curvature is not finite");
  // §8.4 curvature coordinate γ' = min(κ/10, 4), ic = trunc(γ') clamped to [0, 3], γ = γ' - ic.
  // Quirk reproduced: for κ < 0, trunc gives ic = 0 and γ = γ' < 0, a linear extrapolation of
  // columns 0 -> 1 to negative curvature, bounded only by the final max(·, 0).
  const double gp = std::min(kappa / kBendCurvatureStep, static_cast<double>(kBendCols - 1));
  const int ic = static_cast<int>(std::clamp(std::trunc(gp), 0.0, static_cast<double>(kBendCols - 2)));
  const double gamma = gp - ic;
  // Direction coordinate b = |atan2(du_v, du_u)| 4/π in [0, 4], folded into [0, 2] (0°..90°);
  // ir = trunc(b) clamped to [0, 1], β = b - ir.
  constexpr double kQuarterTurn = kBendRows - 1;  // b of a 90° edge (rows are 45° apart)
  double b = std::abs(std::atan2(du.y(), du.x())) * kQuarterTurn / (0.5 * kPi);
  if (b > kQuarterTurn) b = 2.0 * kQuarterTurn - b;
  const int ir = static_cast<int>(std::clamp(std::trunc(b), 0.0, static_cast<double>(kBendRows - 2)));
  const double beta = b - ir;
  const auto& B = bending_;
  const double k = (1 - beta) * (1 - gamma) * B[ir][ic] + beta * (1 - gamma) * B[ir + 1][ic] +
                   (1 - beta) * gamma * B[ir][ic + 1] + beta * gamma * B[ir + 1][ic + 1];
  return std::max(0.0, k);
}

double DataMaterial::bending_edge_stiffness(double kappa, const Eigen::Vector2d& du_side0,
                                            const Eigen::Vector2d& du_side1) const {
  // §8.4: k_e = min(k_side0, k_side1) / (1 + w_max D_e), D_e = 0 (no plasticity)
  return std::min(bending_side_stiffness(kappa, du_side0), bending_side_stiffness(kappa, du_side1));
}

double hinge_curvature(double theta, double rest_length, double area0, double area1) {
  return theta * rest_length / (area0 + area1);  // §8.4, κ = θ l / (A0 + A1)
}

void load_material_data(Material& m, const std::string& base_dir, const std::string& key_path) {
  // key_path names `data`; its siblings are named from the same parent
  const std::string parent = key_path.size() >= 5 && key_path.compare(key_path.size() - 5, 5, ".data") == 0
                                 ? key_path.substr(0, key_path.size() - 4)
                                 : std::string();
  if (m.data.empty()) {
    m.data_table.reset();
    const std::pair<const char*, double> mults[] = {
        {"thicken", m.thicken}, {"density_mult", m.density_mult}, {"stretching_mult", m.stretching_mult}, {"bending_mult", m.bending_mult}};
    for (const auto& [name, value] : mults)
      if (value != 1.0)
        throw ConfigError(parent + name, "applies only to a data-driven material; set 'data' to a material file");
    if (!m.stiffness_derivative)
      throw ConfigError(parent + "stiffness_derivative", "applies only to a data-driven material; set 'data' to a material file");
    return;
  }
  namespace fs = std::filesystem;
  fs::path path(m.data);
  if (path.is_relative() && !base_dir.empty()) path = fs::path(base_dir) / path;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ConfigError(key_path, "material file '" + path.string() + "' not found");
  const MaterialTable table = read_material_table(path.string());
  MaterialMultipliers mult;
  mult.density_mult = m.density_mult;
  mult.stretching_mult = m.stretching_mult;
  mult.bending_mult = m.bending_mult;
  mult.thicken = m.thicken;
  m.data_table = std::make_shared<const DataMaterial>(table, mult, path.string());
}

const DataMaterial* data_material_of(const Material& m) {
  if (m.data.empty()) return nullptr;
  if (!m.data_table)
    throw ConfigError("material.data", "the material file '" + m.data +
                                           "' was not loaded (physics::load_material_data must run before the state is built)");
  return m.data_table.get();
}

double effective_density(const Material& m) {
  const DataMaterial* d = data_material_of(m);
  return d ? d->density() : m.density;
}

}  // namespace loom::physics
