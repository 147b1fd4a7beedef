// Assembly and validation of the torsional network (model.hpp).
#include "geardyn/model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "geardyn/error.hpp"

namespace geardyn {
namespace {

constexpr double kExact = 1e-12;  // relative: assembly is a few exact products and sums

TEST(Model, PaperEquations27Matrices) {
  // Equations (27): K = [[K1, -K1, 0, 0], [-K1, K1 + Ka rb1², -Ka rb1 rb2, 0],
  //                      [0, -Ka rb1 rb2, K2 + Ka rb2², -K2], [0, 0, -K2, K2]], C likewise.
  Model m;
  const double k1 = 700, k2 = 7000, ka = 3e8, c1 = 0.003, c2 = 0.08, ca = 1400, r1 = 0.025, r2 = 0.048;
  m.rotors = {{"m", 8e-4}, {"p", 9e-5}, {"w", 8e-3}, {"l", 4e-2}};
  m.shafts = {{"I", 0, 1, k1, c1}, {"II", 2, 3, k2, c2}};
  m.meshes = {{"g", 1, 2, r1, r2, ka, ca}};
  const Matrices x = assemble(m);
  Eigen::Matrix4d K;
  K << k1, -k1, 0, 0, -k1, k1 + ka * r1 * r1, -ka * r1 * r2, 0, 0, -ka * r1 * r2, k2 + ka * r2 * r2, -k2, 0, 0, -k2, k2;
  Eigen::Matrix4d C;
  C << c1, -c1, 0, 0, -c1, c1 + ca * r1 * r1, -ca * r1 * r2, 0, 0, -ca * r1 * r2, c2 + ca * r2 * r2, -c2, 0, 0, -c2, c2;
  EXPECT_LE((x.K - K).norm(), kExact * K.norm());
  EXPECT_LE((x.C - C).norm(), kExact * C.norm());
  EXPECT_EQ(x.M.diagonal(), Eigen::Vector4d(8e-4, 9e-5, 8e-3, 4e-2));
}

TEST(Model, GroundAddsToTheDiagonal) {
  Model m;
  m.rotors = {{"a", 1.0}, {"b", 2.0}};
  m.shafts = {{"s", 0, 1, 10.0, 0.0}};
  m.grounds = {{"g", 1, 5.0, 0.5}};
  const Matrices x = assemble(m);
  EXPECT_DOUBLE_EQ(x.K(1, 1), 15.0);
  EXPECT_DOUBLE_EQ(x.C(1, 1), 0.5);
  EXPECT_DOUBLE_EQ(x.K(0, 0), 10.0);
}

TEST(Model, DisconnectedRotorsAreNamed) {
  Model m;
  m.rotors = {{"a", 1.0}, {"b", 1.0}, {"c", 1.0}, {"d", 1.0}};
  m.shafts = {{"s", 0, 1, 10.0, 0.0}};
  try {
    validate(m);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string s = e.what();
    EXPECT_NE(s.find("'c', 'd'"), std::string::npos) << s;
  }
}

TEST(Model, GroundedRotorsConnectThroughTheFrame) {
  Model m;
  m.rotors = {{"a", 1.0}, {"b", 1.0}};
  m.grounds = {{"ga", 0, 1.0, 0.0}, {"gb", 1, 1.0, 0.0}};
  EXPECT_NO_THROW(validate(m));
}

TEST(Model, SingleRotorIsValid) {
  Model m;
  m.rotors = {{"only", 1.0}};
  EXPECT_NO_THROW(validate(m));
}

TEST(Model, RejectsNonPhysicalValues) {
  Model m;
  m.rotors = {{"a", 1.0}, {"b", 1.0}};
  m.shafts = {{"s", 0, 1, 10.0, 0.0}};
  Model bad = m;
  bad.rotors[0].inertia = 0.0;
  EXPECT_THROW(validate(bad), InputError);
  bad = m;
  bad.shafts[0].stiffness = -1.0;
  EXPECT_THROW(validate(bad), InputError);
  bad = m;
  bad.shafts[0].damping = std::nan("");
  EXPECT_THROW(validate(bad), InputError);
  bad = m;
  bad.meshes = {{"g", 0, 0, 0.01, 0.01, 1e8, 0.0}};
  EXPECT_THROW(validate(bad), InputError);
}

TEST(Model, Acta2022FormulaInPaperUnits) {
  // paper-reproduction.md: i = 1.8, d1 = 54 mm, 20°, β = 0, ν = 0.3, E = 210 000 MPa with π = 3.14
  // in the degree conversion gives Ka1 = 374 753.760116 N/mm. With exact π the same formula gives
  // 3.74844898504e8 N/m (the "as published" reading).
  const double deg_paper = 3.14 / 180.0;
  EXPECT_NEAR(acta2022_mesh_stiffness(0.054, 1.8, 20 * deg_paper, 20 * deg_paper, 0.0, 210e9, 0.3, 210e9, 0.3),
              374753.760116e3, 1e-9 * 374753.760116e3);
  const double deg = 3.141592653589793 / 180.0;
  EXPECT_NEAR(acta2022_mesh_stiffness(0.054, 1.8, 20 * deg, 20 * deg, 0.0, 210e9, 0.3, 210e9, 0.3), 3.74844898504e8,
              1e-10 * 3.74844898504e8);
}

TEST(Model, DampingFromRatio) {
  // paper-reproduction.md, ξshaft = 0.006, ξmesh = 0.10 on the as-published model.
  EXPECT_NEAR(shaft_damping_from_ratio(0.006, 763.725101, 804.57e-6, 92.213e-6), 0.00301636636, 1e-9);
  const double c20 = std::cos(20 * 3.141592653589793 / 180);
  EXPECT_NEAR(mesh_damping_from_ratio(0.10, 3.74844898504e8, 0.054 * c20 / 2, 92.213e-6, 0.102 * c20 / 2, 8180.15e-6),
              1436.9434, 1e-4);
}

}  // namespace
}  // namespace geardyn
