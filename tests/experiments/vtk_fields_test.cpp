// The ParaView output's building blocks (experiments/export): per-face measures, the VTK XML
// text, and frame-averaged velocities located in material space.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "loom/core/errors.hpp"
#include "loom/experiments/export/face_fields.hpp"
#include "loom/experiments/export/material_locator.hpp"
#include "loom/experiments/export/vtk_series.hpp"
#include "loom/experiments/export/vtk_writer.hpp"

using namespace loom::experiments::vtk;

namespace {
// x = R * [A u; 0]: a stretch A of the material plane, then a rotation into 3-D.
Eigen::Vector3d deform(const Eigen::Matrix2d& A, const Eigen::Vector2d& u) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector2d a = A * u;
  return R * Eigen::Vector3d(a.x(), a.y(), 0.0) + Eigen::Vector3d(0.3, -1, 2);
}
}  // namespace

TEST(VtkFields, PrincipalStretchesOfAKnownDeformation) {
  const double c = std::cos(0.4), s = std::sin(0.4);
  Eigen::Matrix2d Q;
  Q << c, -s, s, c;
  const Eigen::Matrix2d A = Q * Eigen::Vector2d(2.0, 0.5).asDiagonal() * Q.transpose();  // stretches 2 and 1/2 along rotated axes
  const Eigen::Vector2d u0(0.1, 0.2), u1(0.4, 0.25), u2(0.2, 0.6);
  const Stretches st = principal_stretches(deform(A, u0), deform(A, u1), deform(A, u2), u0, u1, u2);
  EXPECT_NEAR(st.max, 2.0, 1e-12);
  EXPECT_NEAR(st.min, 0.5, 1e-12);
  const Stretches rest = principal_stretches(deform(Eigen::Matrix2d::Identity(), u0), deform(Eigen::Matrix2d::Identity(), u1),
                                             deform(Eigen::Matrix2d::Identity(), u2), u0, u1, u2);
  EXPECT_NEAR(rest.max, 1.0, 1e-12);
  EXPECT_NEAR(rest.min, 1.0, 1e-12);
  const Stretches degenerate = principal_stretches(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                                   u0, u0, u2);
  EXPECT_TRUE(std::isnan(degenerate.max));
}

TEST(VtkFields, SizingMeasuresOfAKnownTensor) {
  const double c = std::cos(1.1), s = std::sin(1.1);
  Eigen::Matrix2d Q;
  Q << c, -s, s, c;
  // Edges of 1 cm along one direction, 4 cm across it.
  const Eigen::Matrix2d M = Q * Eigen::Vector2d(1 / (0.01 * 0.01), 1 / (0.04 * 0.04)).asDiagonal() * Q.transpose();
  const SizingMeasures m = sizing_measures(M);
  EXPECT_NEAR(m.length_min, 0.01, 1e-14);
  EXPECT_NEAR(m.length_max, 0.04, 1e-14);
  EXPECT_NEAR(m.anisotropy, 4.0, 1e-12);
  EXPECT_NEAR(sizing_measures(Eigen::Matrix2d::Identity() * 25).anisotropy, 1.0, 1e-15);
  EXPECT_TRUE(std::isnan(sizing_measures(Eigen::Matrix2d::Zero()).length_min)) << "no tensor: NaN, not infinity";
  Eigen::Matrix2d indefinite;
  indefinite << 1, 0, 0, -1;
  EXPECT_TRUE(std::isnan(sizing_measures(indefinite).anisotropy));
}

TEST(VtkFields, MinimumAngles) {
  EXPECT_NEAR(min_angle_deg(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)), 45.0, 1e-12);
  EXPECT_NEAR(min_angle_deg(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(0.5, std::sqrt(3.0) / 2)), 60.0, 1e-12);
  EXPECT_NEAR(min_angle_deg(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, std::sqrt(3.0)), Eigen::Vector3d(0, 1, 0)), 30.0,
              1e-12);
  EXPECT_EQ(min_angle_deg(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 0)), 0.0);
}

TEST(VtkWriter, Base64OfKnownStrings) {
  auto b64 = [](const std::string& s) { return base64(reinterpret_cast<const unsigned char*>(s.data()), s.size()); };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("M"), "TQ==");
  EXPECT_EQ(b64("Ma"), "TWE=");
  EXPECT_EQ(b64("Man"), "TWFu");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
}

TEST(VtkWriter, PolyDataTextAndRefusals) {
  PolyData d;
  d.points.resize(3, 3);
  d.points << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  d.triangles.resize(1, 3);
  d.triangles << 0, 1, 2;
  d.cell_data.push_back({"area", 1, {0.5}});
  d.point_data.push_back({"velocity", 3, std::vector<double>(9, 0.0)});
  const std::string text = vtp_text(d);
  EXPECT_NE(text.find("NumberOfPoints=\"3\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPolys=\"1\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"area\""), std::string::npos);
  EXPECT_EQ(text, vtp_text(d)) << "the same data must give the same bytes";
  d.cell_data[0].values.push_back(1.0);
  try {
    vtp_text(d);
    ADD_FAILURE() << "a cell array of the wrong size was written";
  } catch (const loom::Error& e) {
    EXPECT_NE(std::string(e.what()).find("'area'"), std::string::npos) << e.what();
  }
  d.cell_data.clear();
  d.triangles << 0, 1, 3;
  EXPECT_THROW(vtp_text(d), loom::Error);
  const std::string pvd = pvd_text({{0.0, "a_00000.vtp"}, {0.04, "a_00001.vtp"}});
  EXPECT_NE(pvd.find("timestep=\"0.04\" group=\"\" part=\"0\" file=\"a_00001.vtp\""), std::string::npos) << pvd;
}

TEST(VtkSeriesFields, ClothPolyDataHasEveryFieldPerFace) {
  ClothFrame c;
  c.u.resize(4, 2);
  c.u << 0, 0, 1, 0, 1, 1, 0, 1;
  c.x.resize(4, 3);
  c.x << 0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0;  // stretched 2x along material x
  c.faces.resize(2, 3);
  c.faces << 0, 1, 2, 0, 2, 3;
  c.velocity = loom::core::MatX3::Zero(4, 3);
  const PolyData d = cloth_polydata(c, 0.5);
  ASSERT_EQ(d.cell_data.size(), 6u) << "no sizing tensors: no sizing fields";
  for (const DataArray& a : d.cell_data) EXPECT_EQ(a.values.size(), 2u) << a.name;
  EXPECT_EQ(d.cell_data[0].name, "material_size");
  EXPECT_NEAR(d.cell_data[0].values[0], 1.0, 1e-15);
  EXPECT_NEAR(d.cell_data[2].values[0], 2.0, 1e-12);  // stretch_max
  EXPECT_NEAR(d.cell_data[3].values[0], 1.0, 1e-12);  // stretch_min
  EXPECT_NEAR(d.cell_data[4].values[0], 45.0, 1e-12);  // min_angle_material_deg
  EXPECT_NEAR(d.cell_data[5].values[0], std::atan(0.5) * 180 / M_PI, 1e-12);  // world: 2 x 1 right triangle
  c.face_sizing.assign(2, Eigen::Matrix2d::Identity() * 100);
  EXPECT_EQ(cloth_polydata(c, 0.5).cell_data.size(), 9u);
}

TEST(MaterialLocator, RigidTranslationAcrossDifferentTriangulations) {
  // The same unit square split along either diagonal, and with a centre vertex: a remesh.
  FrameMesh before, after;
  before.u.resize(4, 2);
  before.u << 0, 0, 1, 0, 1, 1, 0, 1;
  before.faces.resize(2, 3);
  before.faces << 0, 1, 2, 0, 2, 3;
  after.u.resize(5, 2);
  after.u << 0, 0, 1, 0, 1, 1, 0, 1, 0.3, 0.6;
  after.faces.resize(4, 3);
  after.faces << 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4;
  // World = an affine image of material space, moved by d over the frame.
  auto world = [](const Eigen::Vector2d& u) { return Eigen::Vector3d(u.x() + 0.2 * u.y(), 0.5 * u.y(), 0.1 * u.x()); };
  const Eigen::Vector3d d(0.03, -0.02, 0.05);
  before.x.resize(4, 3);
  for (int i = 0; i < 4; ++i) before.x.row(i) = world(before.u.row(i).transpose()).transpose();
  after.x.resize(5, 3);
  for (int i = 0; i < 5; ++i) after.x.row(i) = (world(after.u.row(i).transpose()) + d).transpose();
  const loom::core::MatX3 v = frame_average_velocity(after, 0.14, before, 0.04);
  ASSERT_EQ(v.rows(), 5);
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(v(i, k), d(k) / 0.1, 1e-12) << "vertex " << i;
  // Forward (frame 0 from frame 1): the same velocity.
  const loom::core::MatX3 fwd = frame_average_velocity(before, 0.04, after, 0.14);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(fwd(i, 1), d(1) / 0.1, 1e-12);
  // A point a rounding error outside the material domain still finds the boundary.
  const MaterialLocator locate(before);
  EXPECT_NEAR(locate.world_position(Eigen::Vector2d(1 + 1e-13, 0.5)).x(), 1.1, 1e-9);
  EXPECT_NEAR(locate.world_position(Eigen::Vector2d(2.0, 0.5)).x(), 1.1, 1e-12) << "far outside: the closest point";
}
