// The data-driven material (ARCSIM_FORMAT.md §8.1-§8.5, §8.9): the material-file reader and its
// errors, the stretching samples and lookup against hand-computed values, the bending stiffness
// (including the negative-curvature extrapolation and the clamp at 40 1/m), finite-difference
// checks of the exact stretching energy (also across lookup cell faces), PSD of the projected
// Hessian, the constant table against the analytic orthotropic kernel, and the wiring into
// build_state and assemble.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <tuple>

#include "fd_support.hpp"
#include "loom/core/errors.hpp"
#include "loom/core/params_io.hpp"
#include "loom/physics/assembly.hpp"
#include "loom/physics/energies/bending.hpp"
#include "loom/physics/energies/data_stretching.hpp"
#include "loom/physics/energies/stretching.hpp"
#include "loom/physics/materials/data_material.hpp"
#include "sheet_support.hpp"
#include "test_support.hpp"

using namespace loom::physics;
using loom::test::rel_error;
using Vec9 = data_stretching::Vec9;
using Mat9 = data_stretching::Mat9;

namespace {
constexpr double kPi = 3.14159265358979323846;
const std::string kDir = loom::test::source_dir() + "/tests/data/materials";

MaterialTable synthetic_table() { return read_material_table(kDir + "/synthetic.json"); }
const DataMaterial& synthetic() {
  static const DataMaterial m(synthetic_table(), {});
  return m;
}

// The strain of grid point (i, j, k) (§8.2).
Eigen::Vector3d grid_strain(double i, double j, double k) { return {-0.25 + i / 30.0, -0.25 + j / 30.0, k / 30.0}; }

// A triangle whose Green strain is G: the unit right triangle with F = [f0 f1], |f0|² = 1 + 2 G00,
// |f1|² = 1 + 2 G11, f0·f1 = 2 G01, rotated by R and translated.
struct Tri {
  Eigen::Matrix2d beta;
  double area;
  Vec9 x;
};
Tri triangle_with_strain(const Eigen::Vector3d& G, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity(),
                         double size = 0.7) {
  Tri t;
  const Eigen::Vector2d u0(0.1, -0.2), u1 = u0 + Eigen::Vector2d(size, 0), u2 = u0 + Eigen::Vector2d(0, size);
  EXPECT_TRUE(stretching::rest_data(u0, u1, u2, t.beta, t.area));
  const double a = std::sqrt(1 + 2 * G[0]);
  const double b = 2 * G[2] / a;
  const double c = std::sqrt(1 + 2 * G[1] - b * b);
  const Eigen::Vector3d f0 = R * Eigen::Vector3d(a, 0, 0), f1 = R * Eigen::Vector3d(b, c, 0);
  const Eigen::Vector3d x0(0.3, -0.1, 0.2);
  t.x << x0, x0 + size * f0, x0 + size * f1;
  return t;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> N(0, 1);
  Eigen::Matrix3d Q;
  for (int i = 0; i < 9; ++i) Q(i / 3, i % 3) = N(rng);
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(Q);
  Eigen::Matrix3d R = qr.householderQ();
  if (R.determinant() < 0) R.col(0) *= -1;
  return R;
}

// A random realisable strain inside the lookup box (§8.3), |2 G01| < |f0| |f1|.
Eigen::Vector3d random_strain(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  const double G00 = -0.2 + 0.85 * U(rng), G11 = -0.2 + 0.85 * U(rng);
  const double lim = 0.5 * std::sqrt((1 + 2 * G00) * (1 + 2 * G11));
  return {G00, G11, 0.9 * lim * (2 * U(rng) - 1)};
}

// The lookup cell of a strain, with the clamp state of each coordinate and the sign of G01: the
// energy is a polynomial in x inside one such key (§8.3).
using CellKey = std::tuple<int, int, int, int, int, int, bool>;
CellKey cell_key(const Eigen::Vector3d& G) {
  const double hi = 29 - 1e-5;
  const double raw[3] = {(G[0] + 0.25) * 30, (G[1] + 0.25) * 30, std::abs(G[2]) * 30};
  int cell[3], side[3];
  for (int a = 0; a < 3; ++a) {
    side[a] = raw[a] < 0 ? -1 : raw[a] > hi ? 1 : 0;
    cell[a] = side[a] ? side[a] * 100 : static_cast<int>(std::floor(raw[a]));
  }
  return {cell[0], cell[1], cell[2], side[0], side[1], side[2], G[2] < 0};
}

// Derivative of f along coordinate i by differences that stay inside the lookup cell of x: central
// when x ± h stay in it, else second-order one-sided towards the side that does.
template <class F>
auto one_cell_derivative(const F& f, const Vec9& x, const Eigen::Matrix2d& beta, int i, double h) {
  const CellKey key = cell_key(data_stretching::green_strain(x, beta));
  auto at = [&](double s) {
    Vec9 y = x;
    y[i] += s * h;
    return y;
  };
  auto in_cell = [&](double s) { return cell_key(data_stretching::green_strain(at(s), beta)) == key; };
  if (in_cell(1) && in_cell(-1)) return decltype(f(x))((f(at(1)) - f(at(-1))) / (2 * h));
  if (in_cell(1) && in_cell(2)) return decltype(f(x))((-3 * f(x) + 4 * f(at(1)) - f(at(2))) / (2 * h));
  EXPECT_TRUE(in_cell(-1) && in_cell(-2)) << "cell narrower than the difference stencil";
  return decltype(f(x))((3 * f(x) - 4 * f(at(-1)) + f(at(-2))) / (2 * h));
}

Vec9 fd_gradient_in_cell(const Tri& t, const DataMaterial& m, double h) {
  auto E = [&](const Vec9& x) { return data_stretching::energy(x, t.beta, t.area, m); };
  Vec9 g;
  for (int i = 0; i < 9; ++i) g[i] = one_cell_derivative(E, t.x, t.beta, i, h);
  return g;
}
Mat9 fd_hessian_in_cell(const Tri& t, const DataMaterial& m, double h) {
  auto g = [&](const Vec9& x) -> Vec9 { return data_stretching::gradient(x, t.beta, t.area, m); };
  Mat9 H;
  for (int i = 0; i < 9; ++i) H.col(i) = one_cell_derivative(g, t.x, t.beta, i, h);
  return H;
}

// Parses material text; returns the error message ("" when it parsed).
std::string material_error(const std::string& text) {
  try {
    parse_material_table(loom::core::parse_json_text(text, "bad.json", true), "bad.json");
  } catch (const loom::Error& e) {
    return e.what();
  }
  return "";
}

const char* kGoodStretching = R"([[1,2,3,4],[1,2,3,4],[1,2,3,4],[1,2,3,4],[1,2,3,4],[1,2,3,4]])";
const char* kGoodBending = R"([[1,2,3,4,5],[1,2,3,4,5],[1,2,3,4,5]])";
std::string material_text(const std::string& density, const std::string& stretching, const std::string& bending) {
  std::string s = "{";
  if (!density.empty()) s += "\"density\": " + density + ",";
  if (!stretching.empty()) s += "\"stretching\": " + stretching + ",";
  if (!bending.empty()) s += "\"bending\": " + bending + ",";
  s.back() = '}';
  return s;
}
}  // namespace

// ---------------------------------------------------------------- the material file (§8.1)

TEST(DataMaterialFile, ReadsTheSyntheticTableWithComments) {
  const MaterialTable t = synthetic_table();
  EXPECT_EQ(t.density, 0.2);
  EXPECT_EQ(t.stretching[0][0], 100);
  EXPECT_EQ(t.stretching[2][3], 90);
  EXPECT_EQ(t.stretching[5][2], 400);
  EXPECT_EQ(t.bending[1][2], 5e-5);
  EXPECT_EQ(t.bending[2][4], 1.5e-4);
}

TEST(DataMaterialFile, ExtraRowsAndColumnsAreIgnored) {
  const MaterialTable a = synthetic_table(), b = read_material_table(kDir + "/extra_entries.json");
  EXPECT_EQ(a.stretching, b.stretching);
  EXPECT_EQ(a.bending, b.bending);
  EXPECT_EQ(a.density, b.density);
}

TEST(DataMaterialFile, EachMalformedFileNamesItsKey) {
  const std::string S = kGoodStretching, B = kGoodBending;
  struct Case {
    std::string text, expect;
  };
  const Case cases[] = {
      {material_text("", S, B), "bad.json: density: missing"},
      {material_text("0", S, B), "bad.json: density: must be positive"},
      {material_text("-0.1", S, B), "bad.json: density: must be positive"},
      {material_text("\"heavy\"", S, B), "bad.json: density: expected a number, got a string"},
      {material_text("0.1", "", B), "bad.json: stretching: missing"},
      {material_text("0.1", S, ""), "bad.json: bending: missing"},
      {material_text("0.1", "3", B), "bad.json: stretching: expected an array of 6 rows, got a number"},
      {material_text("0.1", "[[1,2,3,4],[1,2,3,4],[1,2,3,4],[1,2,3,4],[1,2,3,4]]", B),
       "bad.json: stretching: has 5 rows, needs 6 of 4 numbers"},
      {material_text("0.1", "[[1,2,3,4],[1,2,3,4],[1,2,3],[1,2,3,4],[1,2,3,4],[1,2,3,4]]", B),
       "bad.json: stretching[2]: has 3 numbers, needs 4"},
      {material_text("0.1", "[[1,2,3,4],[1,2,3,4],[1,2,3,\"x\"],[1,2,3,4],[1,2,3,4],[1,2,3,4]]", B),
       "bad.json: stretching[2][3]: expected a number, got a string"},
      {material_text("0.1", "[[1,2,3,4],[1,2,3,4],[1,2,3,4],7,[1,2,3,4],[1,2,3,4]]", B),
       "bad.json: stretching[3]: expected an array of 4 numbers, got a number"},
      {material_text("0.1", S, "[[1,2,3,4,5],[1,2,3,4,5]]"), "bad.json: bending: has 2 rows, needs 3 of 5 numbers"},
      {material_text("0.1", S, "[[1,2,3,4,5],[1,2,3,4],[1,2,3,4,5]]"), "bad.json: bending[1]: has 4 numbers, needs 5"},
      {material_text("0.1", S, "[[1,2,3,4,5],[1,2,3,4,5],[1,2,3,null,5]]"),
       "bad.json: bending[2][3]: expected a number, got null"},
      {"[1, 2]", "bad.json: (top level): expected an object"},
  };
  for (const Case& c : cases) {
    const std::string msg = material_error(c.text);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "input: " << c.text << "\nmessage: " << msg;
  }
  EXPECT_EQ(material_error(material_text("0.1", S, B)), "") << "the good table must parse";
  // non-finite numbers: JSON text cannot hold them (a file with 1e999 is refused while parsing,
  // below), but JSON built in memory can
  loom::core::json j = loom::core::parse_json_text(material_text("0.1", S, B), "bad.json");
  j["stretching"][5][2] = std::nan("");
  try {
    parse_material_table(j, "bad.json");
    ADD_FAILURE() << "NaN must throw";
  } catch (const loom::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: stretching[5][2]: value is not finite"), std::string::npos) << e.what();
  }
  j = loom::core::parse_json_text(material_text("0.1", S, B), "bad.json");
  j["density"] = std::numeric_limits<double>::infinity();
  try {
    parse_material_table(j, "bad.json");
    ADD_FAILURE() << "inf must throw";
  } catch (const loom::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: density: value is not finite"), std::string::npos) << e.what();
  }
}

TEST(DataMaterialFile, SyntaxErrorsAndMissingFilesNameTheFile) {
  const std::string dir = loom::test::temp_dir();
  for (const char* text : {"{\"density\": 0.1,, }", "{\"density\": 1e999}"}) {
    const std::string path = loom::test::write_text(dir, "broken.json", text);
    try {
      read_material_table(path);
      ADD_FAILURE() << "must throw: " << text;
    } catch (const loom::ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos) << e.what();
    }
  }
  Material m;
  m.data = "no_such_material.json";
  try {
    load_material_data(m, dir, "cloths[0].material.data");
    ADD_FAILURE() << "a missing file must throw";
  } catch (const loom::ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cloths[0].material.data"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no_such_material.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
  }
}

TEST(DataMaterialFile, LoadResolvesRelativePathsAndAppliesMultipliers) {
  Material m;
  m.data = "synthetic.json";
  m.density_mult = 1.5;
  m.thicken = 2.0;
  m.stretching_mult = 3.0;
  m.bending_mult = 0.5;
  load_material_data(m, kDir);
  ASSERT_TRUE(m.data_table);
  EXPECT_DOUBLE_EQ(m.data_table->density(), 0.2 * 1.5 * 2.0);  // §8.9
  EXPECT_DOUBLE_EQ(effective_density(m), 0.6);
  // samples scale by stretching_mult·thicken, the bending table by bending_mult·thicken
  for (int i : {0, 7, 20})
    for (int k : {0, 5, 29})
      EXPECT_LT(rel_error(m.data_table->sample(i, 11, k), 6.0 * synthetic().sample(i, 11, k)), 1e-15);
  EXPECT_DOUBLE_EQ(m.data_table->bending()[2][3], 9e-5 * 1.0);
  // an absolute path ignores base_dir
  Material a;
  a.data = kDir + "/synthetic.json";
  load_material_data(a, "/nonexistent");
  EXPECT_DOUBLE_EQ(effective_density(a), 0.2);
}

TEST(DataMaterialFile, MultipliersWithoutDataAndUnloadedTablesAreErrors) {
  Material m;
  m.thicken = 2;
  try {
    load_material_data(m, kDir, "cloths[1].material.data");
    ADD_FAILURE() << "thicken without data must throw";
  } catch (const loom::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cloths[1].material.thicken"), std::string::npos) << e.what();
  }
  Material s;
  s.stiffness_derivative = false;
  EXPECT_THROW(load_material_data(s, kDir), loom::ConfigError);
  Material plain;
  EXPECT_NO_THROW(load_material_data(plain, kDir));
  EXPECT_EQ(effective_density(plain), plain.density);
  // data named but never loaded: building a state must not fall back to the analytic material
  Material unloaded;
  unloaded.data = "synthetic.json";
  try {
    loom::test::sheet_state(1, 1, 1.0, 1.0, unloaded);
    ADD_FAILURE() << "an unloaded table must throw";
  } catch (const loom::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not loaded"), std::string::npos) << e.what();
  }
}

TEST(DataMaterialFile, SceneKeysReadAndWrite) {
  Material m;
  loom::core::read_params(loom::core::json::parse(R"({"data": "gray.json", "thicken": 2, "density_mult": 0.5,
      "stretching_mult": 3, "bending_mult": 4, "stiffness_derivative": false})"),
                          m, "material");
  EXPECT_EQ(m.data, "gray.json");
  EXPECT_EQ(m.thicken, 2);
  EXPECT_EQ(m.density_mult, 0.5);
  EXPECT_EQ(m.stretching_mult, 3);
  EXPECT_EQ(m.bending_mult, 4);
  EXPECT_FALSE(m.stiffness_derivative);
  const loom::core::json j = loom::core::params_to_json(m);
  EXPECT_EQ(j.at("data"), "gray.json");
  EXPECT_EQ(j.at("thicken"), 2.0);
  EXPECT_EQ(j.at("stiffness_derivative"), false);
  EXPECT_THROW(loom::core::read_params(loom::core::json::parse(R"({"thicken": 0})"), m, "material"), loom::ConfigError);
  EXPECT_THROW(loom::core::read_params(loom::core::json::parse(R"({"bending_mult": -1})"), m, "material"), loom::ConfigError);
}

// ---------------------------------------------------------------- stretching samples (§8.2)

TEST(DataMaterialSamples, HandComputedGridPoints) {
  const DataMaterial& m = synthetic();
  const MaterialTable t = synthetic_table();
  auto row = [&](int r) { return Eigen::Vector4d(t.stretching[r][0], t.stretching[r][1], t.stretching[r][2], t.stretching[r][3]); };
  // (7, 7, 0): G00 = G11 = -1/60, compression (s1 < 1): K = 2 S0 = (200, 40, 160, 60)
  EXPECT_LT(rel_error(m.sample(7, 7, 0), Eigen::Vector4d(200, 40, 160, 60)), 1e-15);
  // (0, 29, 0) compressed along u, stretched along v: e1 = (0, 1), φ = 90° -> a = 4 - 1e-6,
  // ia = 3, α = 1 - 1e-6; s1 = sqrt(1 + 2 (-0.25 + 29/30)) > 7/6 -> σ = 1 - 1e-6
  {
    const double s = 1 - 1e-6, al = 1 - 1e-6;
    const Eigen::Vector4d c = (1 - s) * row(0) + s * ((1 - al) * row(4) + al * row(5));
    EXPECT_LT(rel_error(m.sample(0, 29, 0), 2 * c), 1e-14);
    EXPECT_LT(rel_error(m.sample(0, 29, 0), Eigen::Vector4d(320, 80, 800, 120)), 1e-5);
  }
  // (15, 7, 0): G00 = 0.25 along u: C00 = 1.5 > C11, e1 = (1, 0), φ = 0; s1 = sqrt(1.5) -> σ clamps
  {
    const double s = 1 - 1e-6;
    EXPECT_LT(rel_error(m.sample(15, 7, 0), 2 * ((1 - s) * row(0) + s * row(1))), 1e-14);
  }
  // (7, 7, 3): C00 = C11 = 29/30, C01 = 0.2: λ1 = 7/6, e1 ∝ (0.2, 0.2), φ = 45° -> a = 2 (S3);
  // s1 = sqrt(7/6), σ = 6 (sqrt(7/6) - 1) = 0.48074...
  {
    const double s = 6 * (std::sqrt(7.0 / 6.0) - 1);
    EXPECT_NEAR(s, 0.4807407, 1e-7);
    EXPECT_LT(rel_error(m.sample(7, 7, 3), 2 * ((1 - s) * row(0) + s * row(3))), 1e-12);
  }
  // (12, 7, 4): C = [[1 + 2(-0.25 + 0.4), 0.8 / 3 ], [., 29/30]]: λ1 and the angle by hand
  {
    const double C00 = 1 + 2 * (-0.25 + 12.0 / 30), C11 = 29.0 / 30, C01 = 2 * 4.0 / 30;
    const double l1 = 0.5 * (C00 + C11) + std::sqrt(C01 * C01 + 0.25 * (C00 - C11) * (C00 - C11));
    const double phi = std::atan2(C01, l1 - C11);
    const double a = 8 * phi / kPi, s = std::min(6 * (std::sqrt(l1) - 1), 1 - 1e-6);
    ASSERT_GT(a, 1.0);
    ASSERT_LT(a, 2.0);  // between 22.5° (S2) and 45° (S3)
    const Eigen::Vector4d c = (1 - s) * row(0) + s * ((2 - a) * row(2) + (a - 1) * row(3));
    EXPECT_LT(rel_error(m.sample(12, 7, 4), 2 * c), 1e-12);
  }
}

TEST(DataMaterialSamples, AgreeWithAnIndependentEigenDecomposition) {
  // every grid point without an eigenvalue tie: λ1, e1 from Eigen's symmetric solver
  const DataMaterial& m = synthetic();
  const MaterialTable t = synthetic_table();
  int checked = 0;
  for (int i = 0; i < 30; i += 3)
    for (int j = 0; j < 30; j += 2)
      for (int k = 0; k < 30; k += 3) {
        const Eigen::Vector3d G = grid_strain(i, j, k);
        Eigen::Matrix2d C;
        C << 1 + 2 * G[0], 2 * G[2], 2 * G[2], 1 + 2 * G[1];
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(C);
        if (eig.eigenvalues()[1] - eig.eigenvalues()[0] < 1e-9) continue;
        const Eigen::Vector2d e1 = eig.eigenvectors().col(1);
        const double phi = std::atan2(std::abs(e1[1]), std::abs(e1[0]));  // angle of ±e1 from u in [0, 90°]
        const double a = std::min(8 * phi / kPi, 4 - 1e-6), s = std::clamp(6 * (std::sqrt(eig.eigenvalues()[1]) - 1), 0.0, 1 - 1e-6);
        const int ia = static_cast<int>(a);
        Eigen::Vector4d c;
        for (int q = 0; q < 4; ++q)
          c[q] = (1 - s) * t.stretching[0][q] + s * ((1 - (a - ia)) * t.stretching[1 + ia][q] + (a - ia) * t.stretching[2 + ia][q]);
        EXPECT_LT(rel_error(m.sample(i, j, k), 2 * c.cwiseMax(0.0)), 1e-9) << i << " " << j << " " << k;
        ++checked;
      }
  EXPECT_GT(checked, 500);
}

TEST(DataMaterialSamples, NegativeCoefficientsClampToZero) {
  MaterialTable t = synthetic_table();
  for (int r = 1; r < 6; ++r) t.stretching[r][1] = -100;  // coupling negative at large stretch
  const DataMaterial m(t, {});
  EXPECT_EQ(m.sample(0, 29, 0)[1], 0.0);            // σ ≈ 1: c1 ≈ -100 -> 0
  EXPECT_DOUBLE_EQ(m.sample(7, 7, 0)[1], 2 * 20.0);  // at rest S0 only
}

// ---------------------------------------------------------------- lookup (§8.3)

TEST(DataMaterialLookup, GridPointsInteriorPointsAndClamps) {
  const DataMaterial& m = synthetic();
  // at a grid point the lookup returns the sample
  const Eigen::Vector3d g = grid_strain(10, 12, 3);
  EXPECT_LT(rel_error(m.stretching_stiffness(g[0], g[1], g[2]).K, m.sample(10, 12, 3)), 1e-13);
  // inside cell (10, 12, 3) at fractions (0.25, 0.5, 0.75): the trilinear blend
  const Eigen::Vector3d p = grid_strain(10.25, 12.5, 3.75);
  Eigen::Vector4d K = Eigen::Vector4d::Zero();
  const double w[2][3] = {{0.75, 0.5, 0.25}, {0.25, 0.5, 0.75}};
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) K += w[a][0] * w[b][1] * w[c][2] * m.sample(10 + a, 12 + b, 3 + c);
  EXPECT_LT(rel_error(m.stretching_stiffness(p[0], p[1], p[2]).K, K), 1e-13);
  // the sign of the shear is ignored; its derivative flips
  const StretchStiffness sp = m.stretching_stiffness(p[0], p[1], p[2]), sn = m.stretching_stiffness(p[0], p[1], -p[2]);
  EXPECT_LT(rel_error(sp.K, sn.K), 1e-15);
  EXPECT_LT(rel_error(sp.dK.col(2), -sn.dK.col(2)), 1e-15);
  EXPECT_GT(sp.dK.col(2).norm(), 0.0);
  // clamped coordinates: constant beyond the box, no derivative there
  const StretchStiffness far = m.stretching_stiffness(2.0, -0.9, 1.5);
  const StretchStiffness edge = m.stretching_stiffness(-0.25 + (29 - 1e-5) / 30, -0.25, (29 - 1e-5) / 30);
  EXPECT_LT(rel_error(far.K, edge.K), 1e-12);
  EXPECT_EQ(far.dK.norm(), 0.0);
  EXPECT_EQ(far.d2K.norm(), 0.0);
  // at the upper clamp the cell is 28 with fraction 1 - 1e-5: within 1e-5 of sample 29
  EXPECT_LT(rel_error(edge.K, m.sample(29, 0, 29)), 1e-4);
}

TEST(DataMaterialLookup, DerivativesMatchFiniteDifferencesInsideACell) {
  const DataMaterial& m = synthetic();
  const auto seed = loom::test::test_seed(77);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.1, 0.9);  // fractions away from the cell faces
  std::uniform_int_distribution<int> cell(0, 27);
  const double h = 1e-7;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d G = grid_strain(cell(rng) + U(rng), cell(rng) + U(rng), cell(rng) + U(rng));
    const Eigen::Vector3d Gs(G[0], G[1], trial % 2 ? G[2] : -G[2]);
    const StretchStiffness s = m.stretching_stiffness(Gs[0], Gs[1], Gs[2]);
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d up = Gs, dn = Gs;
      up[a] += h, dn[a] -= h;
      const StretchStiffness su = m.stretching_stiffness(up[0], up[1], up[2]), sd = m.stretching_stiffness(dn[0], dn[1], dn[2]);
      const Eigen::Vector4d dK_fd = (su.K - sd.K) / (2 * h);
      // (absolute floors: a cell with equal corners has dK = 0 and FD noise ~1e-6)
      EXPECT_LT((s.dK.col(a) - dK_fd).norm(), 1e-6 * s.dK.col(a).norm() + 1e-3) << "trial " << trial << " axis " << a;
      // mixed second derivatives: ∂/∂G_a of ∂K/∂G_b, b > a
      for (int b = a + 1; b < 3; ++b) {
        const int col = a == 0 ? (b == 1 ? 0 : 1) : 2;
        const Eigen::Vector4d d2_fd = (su.dK.col(b) - sd.dK.col(b)) / (2 * h);
        EXPECT_LT((s.d2K.col(col) - d2_fd).norm(), 1e-6 * s.d2K.col(col).norm() + 1e-1) << "trial " << trial << " axes " << a << b;
      }
    }
  }
}

// ---------------------------------------------------------------- bending (§8.4)

TEST(DataMaterialBending, HandComputedStiffness) {
  const DataMaterial& m = synthetic();
  const Eigen::Vector2d u(1, 0), v(0, 1), diag(1, 1), d225(std::cos(kPi / 8), std::sin(kPi / 8));
  // rows 0°: 1,2,4,7,11 (e-5); 45°: 2,3,5,8,12; 90°: 3,3.5,6,9,15
  EXPECT_NEAR(m.bending_side_stiffness(0, u), 1e-5, 1e-18);
  EXPECT_NEAR(m.bending_side_stiffness(15, u), 3e-5, 1e-18);            // γ' = 1.5: columns 1, 2
  EXPECT_NEAR(m.bending_side_stiffness(25, diag), 6.5e-5, 1e-18);       // 45°, columns 2, 3
  EXPECT_NEAR(m.bending_side_stiffness(10, d225), 2.5e-5, 1e-18);       // 22.5°: rows 0, 1
  EXPECT_NEAR(m.bending_side_stiffness(35.5, v), 0.45 * 9e-5 + 0.55 * 1.5e-4, 1e-18);
  // the edge's orientation does not matter: 180° folds to 0°, 135° to 45°, -90° to 90°
  EXPECT_NEAR(m.bending_side_stiffness(15, -u), 3e-5, 1e-18);
  EXPECT_NEAR(m.bending_side_stiffness(25, Eigen::Vector2d(-1, 1)), 6.5e-5, 1e-18);
  EXPECT_NEAR(m.bending_side_stiffness(35.5, -v), 0.45 * 9e-5 + 0.55 * 1.5e-4, 1e-18);
  // clamp at κ >= 40: the last column
  EXPECT_NEAR(m.bending_side_stiffness(40, u), 1.1e-4, 1e-18);
  EXPECT_NEAR(m.bending_side_stiffness(1e6, u), 1.1e-4, 1e-18);
  EXPECT_NEAR(m.bending_side_stiffness(40, v), 1.5e-4, 1e-18);
  // Quirk (§8.4): negative κ extrapolates columns 0 -> 1 linearly, floored at 0 only
  EXPECT_NEAR(m.bending_side_stiffness(-5, u), 1.5 * 1e-5 - 0.5 * 2e-5, 1e-18);   // 0.5e-5
  EXPECT_EQ(m.bending_side_stiffness(-10, u), 0.0);                                // 2·1e-5 - 2e-5
  EXPECT_EQ(m.bending_side_stiffness(-30, u), 0.0);                                // negative -> 0
  EXPECT_NEAR(m.bending_side_stiffness(-10, v), 2 * 3e-5 - 3.5e-5, 1e-18);         // 2.5e-5 on the 90° row
  EXPECT_NEAR(m.bending_side_stiffness(-1e3, v), 0.0, 0.0);
  // the edge stiffness is the smaller side
  EXPECT_NEAR(m.bending_edge_stiffness(15, u, v), 3e-5, 1e-18);
  // multipliers: bending_mult·thicken
  MaterialMultipliers mult;
  mult.bending_mult = 2, mult.thicken = 1.5;
  const DataMaterial scaled(synthetic_table(), mult);
  EXPECT_NEAR(scaled.bending_side_stiffness(15, u), 3 * 3e-5, 1e-18);
  // κ = θ l / (A0 + A1)
  EXPECT_DOUBLE_EQ(hinge_curvature(0.3, 0.1, 0.0025, 0.0025), 6.0);
  EXPECT_THROW(m.bending_side_stiffness(std::nan(""), u), loom::SolverError);
}

TEST(DataMaterialBending, HingeStiffnessUsesArcsimsSignedAngle) {
  // one hinge of a 1x1 sheet; lift the vertex opposite in the second face
  Material mat;
  mat.data = "synthetic.json";
  load_material_data(mat, kDir);
  State s = loom::test::sheet_state(1, 1, 0.1, 0.1, mat);
  ASSERT_EQ(s.num_hinges(), 1);
  const Eigen::Vector4i h = s.hinges.row(0).transpose();
  // ARCSim's θ literally (§7.4): ê = unit(x(n0) - x(n1)), n̂0 the normal of the face in which the
  // edge runs n0 -> n1 counter-clockwise, n̂1 the other's, in their corner order
  auto arcsim_theta = [&]() {
    Eigen::Vector3d n[2];
    for (int f = 0; f < s.num_faces(); ++f) {
      const Eigen::Vector3i t = s.faces.row(f).transpose();
      bool runs = false;
      for (int c = 0; c < 3; ++c) runs |= t[c] == h[0] && t[(c + 1) % 3] == h[1];
      const Eigen::Vector3d x0 = s.x.row(t[0]), x1 = s.x.row(t[1]), x2 = s.x.row(t[2]);
      n[runs ? 0 : 1] = (x1 - x0).cross(x2 - x0).normalized();
    }
    const Eigen::Vector3d e = (s.x.row(h[0]) - s.x.row(h[1])).transpose().normalized();
    return std::atan2(e.dot(n[0].cross(n[1])), n[0].dot(n[1]));
  };
  const Eigen::Vector2d du = (s.u.row(h[1]) - s.u.row(h[0])).transpose();
  const double l = du.norm(), A = 0.1 * 0.1;  // A0 + A1: the whole square
  for (double lift : {0.02, -0.02}) {
    s.x(h[3], 2) = lift;  // the sheet lies in z = 0 with normals +z
    const double theta = arcsim_theta();
    bending::Vec12 hx;
    for (int a = 0; a < 4; ++a) hx.segment<3>(3 * a) = s.x.row(h[a]).transpose();
    EXPECT_NEAR(theta, -bending::dihedral_angle(hx), 1e-14) << "ARCSim's θ is minus Loom's";
    const double expected = synthetic().bending_edge_stiffness(theta * l / A, du, du);
    EXPECT_NEAR(hinge_bending_stiffness(s)[0], expected, 1e-18);
    EXPECT_NE(expected, synthetic().bending_edge_stiffness(-theta * l / A, du, du)) << "κ's sign must matter here";
  }
  // lifting along the front normal (+z) gives a positive ARCSim angle
  s.x(h[3], 2) = 0.02;
  EXPECT_GT(arcsim_theta(), 0.0);
}

// ---------------------------------------------------------------- energy and its derivatives

TEST(DataMaterialEnergy, GradientAndHessianMatchFiniteDifferences) {
  const DataMaterial& m = synthetic();
  const auto seed = loom::test::test_seed(2011);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Vector3d G = random_strain(rng);
    const Tri t = triangle_with_strain(G, random_rotation(rng));
    const Vec9 g = data_stretching::gradient(t.x, t.beta, t.area, m);
    ASSERT_GT(g.norm(), 1e-3) << "gradient trivially small, the test would prove nothing";
    EXPECT_LT(rel_error(g, fd_gradient_in_cell(t, m, 1e-7)), 1e-6) << "trial " << trial << " G " << G.transpose();
    const Mat9 H = data_stretching::hessian(t.x, t.beta, t.area, m, false);
    EXPECT_LT(rel_error(H, fd_hessian_in_cell(t, m, 1e-7)), 1e-6) << "trial " << trial << " G " << G.transpose();
    EXPECT_LT(rel_error(H, Mat9(H.transpose())), 1e-14);
  }
}

TEST(DataMaterialEnergy, ContinuousAcrossCellFacesWithOneSidedDerivatives) {
  const DataMaterial& m = synthetic();
  // strains on a face of the lookup grid in each coordinate: p = 17, q = 9, r = 6 exactly
  const Eigen::Vector3d faces[3] = {grid_strain(17, 9.3, 4.6), grid_strain(17.4, 9, 4.6), grid_strain(17.4, 9.3, 6)};
  for (int a = 0; a < 3; ++a) {
    double jump[3];
    const double eps[3] = {1e-4, 1e-6, 1e-8};
    for (int e = 0; e < 3; ++e) {
      Eigen::Vector3d lo = faces[a], hi = faces[a];
      lo[a] -= eps[e], hi[a] += eps[e];
      const Tri tl = triangle_with_strain(lo), th = triangle_with_strain(hi);
      jump[e] = std::abs(data_stretching::energy(th.x, th.beta, th.area, m) - data_stretching::energy(tl.x, tl.beta, tl.area, m));
    }
    // a continuous energy: the difference shrinks with the gap (linearly), it does not stay
    EXPECT_GT(jump[0], 0.0);
    EXPECT_LT(jump[2], 1e-3 * jump[0] + 1e-14) << "axis " << a;
    // the gradient is only piecewise smooth: dK/dG jumps across the face
    {
      Eigen::Vector3d lo = faces[a], hi = faces[a];
      lo[a] -= 1e-9, hi[a] += 1e-9;
      const Tri tl = triangle_with_strain(lo), th = triangle_with_strain(hi);
      const Vec9 gl = data_stretching::gradient(tl.x, tl.beta, tl.area, m), gh = data_stretching::gradient(th.x, th.beta, th.area, m);
      std::printf("axis %d: energy gap %.3g at 1e-4, %.3g at 1e-8; gradient jump %.3g of %.3g\n", a, jump[0], jump[2],
                  (gh - gl).norm(), gl.norm());
      EXPECT_GT((gh - gl).norm(), 1e-6 * gl.norm()) << "axis " << a << ": expected a kink at the cell face";
    }
    // one-sided finite differences on each side, 1e-5 away from the face in strain
    for (double side : {-1.0, 1.0}) {
      Eigen::Vector3d G = faces[a];
      G[a] += side * 1e-5;
      const Tri t = triangle_with_strain(G);
      const Vec9 g = data_stretching::gradient(t.x, t.beta, t.area, m);
      EXPECT_LT(rel_error(g, fd_gradient_in_cell(t, m, 1e-8)), 1e-5) << "axis " << a << " side " << side;
      EXPECT_LT(rel_error(data_stretching::hessian(t.x, t.beta, t.area, m, false), fd_hessian_in_cell(t, m, 1e-8)), 1e-5)
          << "axis " << a << " side " << side;
    }
  }
}

TEST(DataMaterialEnergy, ProjectedHessianIsPositiveSemiDefinite) {
  const DataMaterial& m = synthetic();
  const auto seed = loom::test::test_seed(4242);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  int indefinite = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // inside the box, and some random placements far outside it (clamped lookup)
    Tri t = triangle_with_strain(random_strain(rng), random_rotation(rng));
    if (trial % 4 == 3)
      for (int a = 0; a < 3; ++a) t.x.segment<3>(3 * a) += loom::test::random_vec(rng, 0.5);
    for (bool exact : {true, false}) {
      const Mat9 H = exact ? data_stretching::hessian(t.x, t.beta, t.area, m, true)
                           : data_stretching::frozen_hessian(t.x, t.beta, t.area, m, true);
      const Mat9 raw = exact ? data_stretching::hessian(t.x, t.beta, t.area, m, false)
                             : data_stretching::frozen_hessian(t.x, t.beta, t.area, m, false);
      Eigen::SelfAdjointEigenSolver<Mat9> eig(H), eig_raw(raw);
      const double scale = eig.eigenvalues().cwiseAbs().maxCoeff();
      EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-9 * scale) << "trial " << trial << (exact ? " exact" : " frozen");
      if (exact && eig_raw.eigenvalues().minCoeff() < -1e-6 * scale) ++indefinite;
    }
  }
  std::printf("exact Hessians that needed the projection: %d of 200\n", indefinite);
}

TEST(DataMaterialEnergy, FrozenForceIsArcsimsForce) {
  // §8.3: f = -A [k0 G00 ∇G00 + k2 G11 ∇G11 + k1 (G00 ∇G11 + G11 ∇G00) + 2 k3 G01 ∇G01], K = K(G):
  // the gradient of the energy with K held at its value here
  const DataMaterial& m = synthetic();
  const auto seed = loom::test::test_seed(9);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 10; ++trial) {
    const Tri t = triangle_with_strain(random_strain(rng), random_rotation(rng));
    const Eigen::Vector3d G0 = data_stretching::green_strain(t.x, t.beta);
    const Eigen::Vector4d K = m.stretching_stiffness(G0[0], G0[1], G0[2]).K;
    std::function<double(const Vec9&)> E_frozen = [&](const Vec9& x) {
      const Eigen::Vector3d G = data_stretching::green_strain(x, t.beta);
      return 0.5 * t.area * (K[0] * G[0] * G[0] + 2 * K[1] * G[0] * G[1] + K[2] * G[1] * G[1] + 2 * K[3] * G[2] * G[2]);
    };
    EXPECT_LT(rel_error(data_stretching::frozen_gradient(t.x, t.beta, t.area, m), loom::test::fd_gradient<9>(E_frozen, t.x, 1e-6)), 1e-7);
    EXPECT_NEAR(data_stretching::energy(t.x, t.beta, t.area, m), E_frozen(t.x), 1e-12 * std::abs(E_frozen(t.x)));
  }
  // ARCSim's Jacobian: with G00, G11 >= 0 and no shear it is the K-frozen exact Hessian; under
  // compression the G⁺ clamp drops the negative geometric terms
  const Tri s = triangle_with_strain({0.3, 0.1, 0.0});
  const Eigen::Vector3d Gs = data_stretching::green_strain(s.x, s.beta);
  const Eigen::Vector4d Ks = m.stretching_stiffness(Gs[0], Gs[1], Gs[2]).K;
  const stretching::Stiffness kf{Ks[0], Ks[1], Ks[2], 2 * Ks[3]};
  EXPECT_LT(rel_error(data_stretching::frozen_hessian(s.x, s.beta, s.area, m, false),
                      stretching::hessian(s.x, s.beta, s.area, kf, false)),
            1e-12);
  const Tri c = triangle_with_strain({-0.1, -0.05, 0.0});
  const Eigen::Vector3d Gc = data_stretching::green_strain(c.x, c.beta);
  const Eigen::Vector4d Kc = m.stretching_stiffness(Gc[0], Gc[1], Gc[2]).K;
  const stretching::Stiffness kc{Kc[0], Kc[1], Kc[2], 2 * Kc[3]};
  const Mat9 frozen = data_stretching::frozen_hessian(c.x, c.beta, c.area, m, false);
  EXPECT_GT(rel_error(frozen, stretching::hessian(c.x, c.beta, c.area, kc, false)), 1e-3);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat9>(frozen).eigenvalues().minCoeff(), -1e-9 * frozen.norm());
}

TEST(DataMaterialEnergy, ConstantTableReproducesTheOrthotropicKernel) {
  // constant.json: every row (c0, c1, c2, c3) = (2500, 500, 2000, 375): K = 2c, Loom's k3 = 2 K3
  const DataMaterial m(read_material_table(kDir + "/constant.json"), {});
  const stretching::Stiffness k{5000, 1000, 4000, 1500};
  const auto seed = loom::test::test_seed(31);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  for (const auto& c : loom::test::triangle_cases(rng, 4)) {
    Eigen::Matrix2d beta;
    double A;
    ASSERT_TRUE(stretching::rest_data(c.u0, c.u1, c.u2, beta, A));
    EXPECT_LT(std::abs(data_stretching::energy(c.x, beta, A, m) - stretching::energy(c.x, beta, A, k)),
              1e-12 * std::abs(stretching::energy(c.x, beta, A, k)))
        << c.kind;
    EXPECT_LT(rel_error(data_stretching::gradient(c.x, beta, A, m), stretching::gradient(c.x, beta, A, k)), 1e-12) << c.kind;
    EXPECT_LT(rel_error(data_stretching::frozen_gradient(c.x, beta, A, m), stretching::gradient(c.x, beta, A, k)), 1e-12) << c.kind;
    for (bool project : {false, true})
      EXPECT_LT(rel_error(data_stretching::hessian(c.x, beta, A, m, project), stretching::hessian(c.x, beta, A, k, project)), 1e-12)
          << c.kind << (project ? " projected" : "");
  }
}

// ---------------------------------------------------------------- wiring: state and assembly

TEST(DataMaterialAssembly, ConstantTableAssemblesLikeTheAnalyticMaterial) {
  Material data;
  data.data = "constant.json";
  load_material_data(data, kDir);
  Material analytic;
  analytic.density = 0.15, analytic.k0 = 5000, analytic.k1 = 1000, analytic.k2 = 4000, analytic.k3 = 1500;
  analytic.bending = 5e-5;
  State sd = loom::test::sheet_state(4, 3, 0.5, 0.4, data), sa = loom::test::sheet_state(4, 3, 0.5, 0.4, analytic);
  const auto seed = loom::test::test_seed(5);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  loom::test::jiggle(sd, rng, 0.03);
  sa.x = sd.x;
  EXPECT_LT(rel_error(sd.mass, sa.mass), 1e-15);
  AssemblyOptions opt;
  opt.terms.gravity = opt.terms.wind = false;
  SystemMatrix Md, Ma;
  AssemblyResult rd, ra;
  assemble(sd, {}, opt, &Md, rd);
  assemble(sa, {}, opt, &Ma, ra);
  EXPECT_GT(rd.stretching_energy, 0.0);
  EXPECT_GT(rd.bending_energy, 0.0);
  EXPECT_NEAR(rd.stretching_energy, ra.stretching_energy, 1e-12 * ra.stretching_energy);
  EXPECT_NEAR(rd.bending_energy, ra.bending_energy, 1e-12 * ra.bending_energy);
  EXPECT_LT(rel_error(rd.force, ra.force), 1e-12);
  EXPECT_LT((Eigen::MatrixXd(Md.matrix()) - Eigen::MatrixXd(Ma.matrix())).norm(), 1e-12 * Eigen::MatrixXd(Ma.matrix()).norm());
}

TEST(DataMaterialAssembly, MassesUseTheEffectiveDensityAndForcesTheTable) {
  Material mat;
  mat.data = "synthetic.json";
  mat.thicken = 2, mat.density_mult = 0.5;
  load_material_data(mat, kDir);
  State s = loom::test::sheet_state(3, 3, 0.3, 0.3, mat);
  EXPECT_NEAR(s.mass.sum(), 0.2 * 0.5 * 2 * 0.09, 1e-15);  // ρ_A density_mult thicken × area
  const auto seed = loom::test::test_seed(8);
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  loom::test::jiggle(s, rng, 0.01);
  AssemblyOptions opt;
  opt.terms = EnergyTerms{true, false, false, false, false};
  AssemblyResult r;
  assemble(s, {}, opt, nullptr, r);
  // the assembled stretching energy and force are the data kernel's, summed over faces
  const DataMaterial& dm = *mat.data_table;
  double E = 0;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * s.num_vertices());
  for (int i = 0; i < s.num_faces(); ++i) {
    Eigen::Matrix2d beta;
    beta << s.Dm_inv(i, 0), s.Dm_inv(i, 1), s.Dm_inv(i, 2), s.Dm_inv(i, 3);
    Vec9 x;
    for (int a = 0; a < 3; ++a) x.segment<3>(3 * a) = s.x.row(s.faces(i, a)).transpose();
    E += data_stretching::energy(x, beta, s.rest_area[i], dm);
    const Vec9 g = data_stretching::gradient(x, beta, s.rest_area[i], dm);
    for (int a = 0; a < 3; ++a) f.segment<3>(3 * s.faces(i, a)) -= g.segment<3>(3 * a);
  }
  EXPECT_NEAR(r.stretching_energy, E, 1e-12 * E);
  EXPECT_LT(rel_error(r.force, f), 1e-12);
  // stiffness_derivative false: ARCSim's frozen force instead
  s.material.stiffness_derivative = false;
  AssemblyResult rf;
  assemble(s, {}, opt, nullptr, rf);
  EXPECT_NEAR(rf.stretching_energy, E, 1e-12 * E);
  EXPECT_GT(rel_error(rf.force, f), 1e-6) << "the frozen force should differ from the exact one";
}
