#pragma once
// The data-driven cloth material of Wang, O'Brien and Ramamoorthi 2011 as ARCSim 0.2.1 implements
// it (ARCSIM_FORMAT.md §8.1-§8.5, §8.9, §2.3): a material file (area density, a 6x4 stretching
// table, a 3x5 bending table), the 30x30x30 grid of stretching stiffness samples K(G) built from
// it, the trilinear lookup of K at a Green strain with its derivatives, and the bending stiffness
// of a hinge side as a function of curvature and edge direction. CGAL-free.
//
// Deviations from the reference, all below 1e-6 relative: every angle is computed with double
// atan2 (the reference uses atan2f, about 1e-7 relative, §8.2, §8.4), and |G01| is taken in double
// (the reference rounds it to single precision, §8.3).
#include <Eigen/Core>
#include <array>
#include <cassert>
#include <memory>
#include <string>
#include <vector>

#include "loom/core/params_io.hpp"
#include "loom/physics/params.hpp"

namespace loom::physics {

// ---- constants of the model (ARCSIM_FORMAT.md §8) ----
namespace data_material {
inline constexpr int kStretchRows = 6;     // §8.1: S0 (rest) and S1..S5 (large stretch, 0°..90°)
inline constexpr int kStretchCols = 4;     // §8.1: (c0, c1, c2, c3) = uu, uu-vv, vv, shear
inline constexpr int kBendRows = 3;        // §8.1: edge direction 0°, 45°, 90°
inline constexpr int kBendCols = 5;        // §8.1: curvature 0, 10, 20, 30, 40 1/m
inline constexpr int kGrid = 30;           // §8.2: samples per strain axis
inline constexpr double kGridStep = 1.0 / kGrid;    // §8.2: strain between grid points
inline constexpr double kStrainOrigin = -0.25;      // §8.2: G00 and G11 of grid index 0
// §8.2 step 5: the direction coordinate a = 8φ/π is clamped below 4 so that ia <= 3
inline constexpr double kDirectionClampEps = 1e-6;
// §8.2 step 6: σ = 6 (s1 - 1), so the large-stretch rows are reached at s1 = 7/6
inline constexpr double kStretchLevelScale = 6.0;
inline constexpr double kStretchLevelClampEps = 1e-6;  // §8.2 step 6: σ <= 1 - 1e-6
inline constexpr double kLookupClampEps = 1e-5;        // §8.3: p, q, r <= 29 - 1e-5
inline constexpr double kBendCurvatureStep = 10.0;     // §8.4: 1/m between bending columns
}  // namespace data_material

// ARCSIM_FORMAT.md §8.1: a material file as written (no multipliers applied).
struct MaterialTable {
  double density = 0.0;  // ρ_A, kg/m^2
  // N/m. Row 0: S0, the stiffness at rest (every direction); rows 1..5: S1..S5 at large stretch for
  // principal-stretch directions 0°, 22.5°, 45°, 67.5°, 90° from the material u axis. Columns:
  // (c0, c1, c2, c3) = uu, uu-vv coupling, vv and shear coefficients.
  std::array<std::array<double, data_material::kStretchCols>, data_material::kStretchRows> stretching{};
  // N m. Row r: edge direction 0°, 45°, 90° from u; column j: curvature κ = 10 j 1/m.
  std::array<std::array<double, data_material::kBendCols>, data_material::kBendRows> bending{};
};

// Reads a material table from parsed JSON. `file` names the source in messages. Throws ParseError
// `file: key: what` for a missing `density`, `stretching` or `bending`, a non-positive or
// non-finite density, a table with fewer than 6x4 (3x5) entries, and a non-number or non-finite
// entry (`file: stretching[2][3]: ...`). Extra rows and columns are ignored, as in the reference
// (§8.1); unknown top-level keys are ignored as well (§1.2).
MaterialTable parse_material_table(const core::json& j, const std::string& file);
// Reads and parses a material file in the ARCSim dialect (JSON with // and /* */ comments).
MaterialTable read_material_table(const std::string& path);

// ARCSIM_FORMAT.md §2.3, §8.9: the effective factors are density_mult·thicken,
// stretching_mult·thicken and bending_mult·thicken.
struct MaterialMultipliers {
  double density_mult = 1.0;
  double stretching_mult = 1.0;
  double bending_mult = 1.0;
  double thicken = 1.0;
};

// The stretching stiffness at a Green strain (§8.3) and its derivatives in G = (G00, G11, G01).
// K is piecewise trilinear in (p, q, r) = 30 (G00 + 0.25, G11 + 0.25, |G01|): within a cell its
// pure second derivatives vanish and its first derivatives are bilinear in the other two
// coordinates; a clamped coordinate contributes no derivative.
struct StretchStiffness {
  Eigen::Vector4d K = Eigen::Vector4d::Zero();           // (k0, k1, k2, k3), N/m
  Eigen::Matrix<double, 4, 3> dK = Eigen::Matrix<double, 4, 3>::Zero();  // column a: ∂K/∂G_a
  // mixed second derivatives ∂²K/∂G_a∂G_b, a != b (column 0: (G00,G11), 1: (G00,G01), 2: (G11,G01))
  Eigen::Matrix<double, 4, 3> d2K = Eigen::Matrix<double, 4, 3>::Zero();
};

// A material table with its multipliers applied and its stretching samples built (§8.2).
class DataMaterial {
 public:
  // Builds the 30³ samples. `source` (the file) names the material in messages.
  DataMaterial(const MaterialTable& table, const MaterialMultipliers& mult, std::string source = "");

  const std::string& source() const { return source_; }
  const MaterialTable& table() const { return table_; }
  const MaterialMultipliers& multipliers() const { return mult_; }
  // Effective area density ρ_A density_mult thicken (kg/m^2, §8.9).
  double density() const { return density_; }
  // Sample (i, j, k), 0 <= i, j, k < 30: K at G00 = -0.25 + i/30, G11 = -0.25 + j/30, G01 = k/30,
  // including the stretching multiplier (N/m).
  const Eigen::Vector4d& sample(int i, int j, int k) const {
    assert(i >= 0 && i < data_material::kGrid && j >= 0 && j < data_material::kGrid && k >= 0 && k < data_material::kGrid);
    return samples_[static_cast<std::size_t>((i * data_material::kGrid + j) * data_material::kGrid + k)];
  }
  // §8.3: K(G) by trilinear lookup, with derivatives. Throws SolverError when G is not finite.
  StretchStiffness stretching_stiffness(double G00, double G11, double G01) const;
  // The bending table times bending_mult·thicken (N m, §8.4).
  const std::array<std::array<double, data_material::kBendCols>, data_material::kBendRows>& bending() const {
    return bending_;
  }
  // §8.4: stiffness of one hinge side at curvature κ (1/m) for the edge's material vector du
  // (from the vert at n0 to the vert at n1, m), in N m. κ must be finite.
  double bending_side_stiffness(double kappa, const Eigen::Vector2d& du) const;
  // §8.4: the edge stiffness, the smaller of the two sides' (no damage: D_e = 0).
  double bending_edge_stiffness(double kappa, const Eigen::Vector2d& du_side0, const Eigen::Vector2d& du_side1) const;

 private:
  std::string source_;
  MaterialTable table_;
  MaterialMultipliers mult_;
  double density_ = 0.0;
  std::vector<Eigen::Vector4d> samples_;  // 30³, index (i 30 + j) 30 + k
  std::array<std::array<double, data_material::kBendCols>, data_material::kBendRows> bending_{};
};

// §8.2 steps 1-8 without the multiplier: 2 max(c, 0) of the table at one strain (N/m). The grid
// samples are this at the grid strains, times stretching_mult·thicken.
Eigen::Vector4d stretching_sample_value(const MaterialTable& table, double G00, double G11, double G01);

// §8.4: hinge curvature κ = θ l / (A0 + A1) (1/m), θ the signed dihedral angle in ARCSim's sign
// convention (rad), l the material rest length (m), A0, A1 the material face areas (m^2).
double hinge_curvature(double theta, double rest_length, double area0, double area1);

// ---- the material of a physics::Material ----

// Loads the table named by `m.data` (a path relative to `base_dir` unless absolute) into
// `m.data_table`, applying the multipliers; clears it when `data` is empty. Throws ConfigError
// `key_path: ...` when the file does not exist or when a multiplier or `stiffness_derivative` is
// set without `data`, and ParseError `file: key: ...` when the file is malformed.
void load_material_data(Material& m, const std::string& base_dir, const std::string& key_path = "material.data");

// The loaded table of a data-driven material, nullptr for an analytic one. Throws ConfigError when
// `data` is set but the table was not loaded (load_material_data was not called).
const DataMaterial* data_material_of(const Material& m);

// The area density masses use (kg/m^2): the table's effective density for a data-driven material,
// else `m.density`.
double effective_density(const Material& m);

}  // namespace loom::physics
